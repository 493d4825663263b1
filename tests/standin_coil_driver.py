"""A stand-in "real" coil driver, written only against the documented topic contract.

It knows nothing of mreseat (no mreseat import: its watchdog and ramp are its own, an
independent implementation of the contract of ``docs/node_graph.md``): it subscribes to a
``std_msgs/Float64`` current setpoint [A] and publishes a ``std_msgs/Float64`` measured
current [A], like a microcontroller driver would: a first-order lag of time constant
``--tau-s`` sampled every ``--dt-s``, within 0..``--max-current-a``.

``--time-mode lockstep`` (default)
    One reply per setpoint (the lag advanced one ``--dt-s`` per setpoint). No watchdog: the
    plant paces the loop and detects silence.
``--time-mode realtime``
    A timer every ``--dt-s`` advances the lag with the latest valid setpoint and publishes
    the current. **Watchdog**: when the last valid setpoint was above 0 A and no valid one
    has arrived for more than ``--command-timeout-s`` (default 20 ms), checked every tick,
    the driver logs it and ramps to 0 A at ``--slew-a-per-s`` (default 200 A/s; ``inf`` =
    at once); the next valid setpoint resumes.

A setpoint is valid when finite and within 0..``--max-current-a``; any other is counted and
ignored (the last valid setpoint is held; in lock-step the reply is the held current).

**The declared limit**: with ``--limit-topic TOPIC`` the driver declares ``--max-current-a``
once at start on TOPIC, a ``std_msgs/Float64`` [A] with reliable, transient-local QoS of
depth 1 (latched: a reader that joins later still receives it), as the contract asks;
without it the driver declares nothing (a driver written before that contract).

**0 A on every stop**: SIGINT, SIGTERM and SIGHUP stop the driver; it ignores setpoints from
then on and ramps to 0 A (real time: on its timer, at most 0.5 s; lock-step: the ramp's
currents published at once), then exits. ``--log PATH`` writes one CSV line per applied
current: ``monotonic_s,current_a,setpoint_a,event`` (``time.monotonic()``, the system-wide
CLOCK_MONOTONIC, so other processes can time the driver's side; events ``start``,
``reply``, ``tick``, ``rejected``, ``trip``, ``ramp``, ``resume``, ``stop``, ``zero``,
``exit``; line-buffered, so a killed driver's log is complete up to its death).

Used by tests/test_ros_graph.py to check that a real driver replaces the simulated one by
remapping alone (docs/node_graph.md, "Swapping in a real coil driver"), by the fault
tests to time 0 A from the amplifier's side, and by tests/test_current_limit.py as a
0..1.8 A amplifier declaring its limit.

    python tests/standin_coil_driver.py --command-topic /drv/setpoint --current-topic /drv/current
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from typing import IO

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64

STOP_RAMP_MAX_S = 0.5
"""Longest the stop waits for the real-time ramp to reach 0 A [s]."""


class StandInDriver(Node):
    """Setpoint in, lagged and limited current out; watchdog and 0 A on stop."""

    def __init__(self, command_topic: str, current_topic: str, tau_s: float, dt_s: float,
                 drop_every: int = 0, *, time_mode: str = "lockstep",
                 command_timeout_s: float = 0.02, slew_a_per_s: float = 200.0,
                 max_current_a: float = 2.0, limit_topic: str = "",
                 log: IO[str] | None = None) -> None:
        super().__init__("standin_coil_driver")
        self.drop_every = drop_every
        self.realtime = time_mode == "realtime"
        self.timeout_s = command_timeout_s
        self.ramp_step_a = slew_a_per_s * dt_s
        self.max_current_a = max_current_a
        self.received = 0
        self.rejected = 0
        self.trips = 0
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.decay = math.exp(-dt_s / tau_s)
        self.current = 0.0
        self.setpoint = 0.0
        self.last_valid_s: float | None = None
        self.ramping = False
        self.stopping = False
        self.log = log
        if limit_topic:  # declared once, latched, before the current is published at all
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.limit_pub = self.create_publisher(Float64, limit_topic, latched)
            self.limit_pub.publish(Float64(data=max_current_a))
        self.pub = self.create_publisher(Float64, current_topic, qos)
        self.sub = self.create_subscription(Float64, command_topic, self.on_setpoint, qos)
        if self.realtime:
            self.create_timer(dt_s, self.on_tick)
        self.write("start")

    def write(self, event: str) -> None:
        if self.log is not None:
            self.log.write(f"{time.monotonic():.9f},{self.current!r},{self.setpoint!r},"
                           f"{event}\n")

    def publish(self, event: str) -> None:
        self.pub.publish(Float64(data=self.current))
        self.write(event)

    def advance(self) -> str:
        """One period: the ramp while tripped or stopping, else the lag."""
        if self.ramping:
            self.current = max(self.current - self.ramp_step_a, 0.0)
            return "zero" if self.current == 0.0 else "ramp"
        target = self.setpoint
        self.current = target + (self.current - target) * self.decay
        return "tick" if self.realtime else "reply"

    def on_setpoint(self, msg: Float64) -> None:
        self.received += 1
        if self.stopping:
            if not self.realtime:
                self.publish(self.advance())
            return
        value = msg.data
        if math.isfinite(value) and 0.0 <= value <= self.max_current_a:
            self.setpoint = value
            self.last_valid_s = time.monotonic()
            if self.ramping:  # valid setpoints are back: follow again
                self.ramping = False
                self.write("resume")
        else:
            self.rejected += 1
            self.write("rejected")
        if self.realtime:
            return
        if self.drop_every and self.received % self.drop_every == 0:
            self.advance()
            return  # a lost reply: the plant must hold the last current and count it
        self.publish(self.advance())

    def on_tick(self) -> None:
        now = time.monotonic()
        if (not self.ramping and not self.stopping and self.setpoint > 0.0
                and self.last_valid_s is not None and now - self.last_valid_s > self.timeout_s):
            self.ramping = True
            self.trips += 1
            self.write("trip")
            print(f"standin: watchdog trip {self.trips}: no valid setpoint on "
                  f"{self.sub.topic_name} for {1e3 * (now - self.last_valid_s):.1f} ms; "
                  "ramping to 0 A", file=sys.stderr, flush=True)
        self.publish(self.advance())

    def stop(self) -> None:
        """Ignore setpoints from now on and ramp to 0 A (lock-step: publish it now)."""
        self.stopping = True
        self.ramping = True
        self.write("stop")
        if not self.realtime:
            while True:
                event = self.advance()
                self.publish(event)
                if event == "zero":
                    break


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--command-topic", required=True)
    parser.add_argument("--current-topic", required=True)
    parser.add_argument("--tau-s", type=float, default=0.005)
    parser.add_argument("--dt-s", type=float, default=0.001)
    parser.add_argument("--drop-every", type=int, default=0,
                        help="never answer every N-th setpoint (0 = answer all; lock-step)")
    parser.add_argument("--time-mode", choices=("lockstep", "realtime"), default="lockstep")
    parser.add_argument("--command-timeout-s", type=float, default=0.02)
    parser.add_argument("--slew-a-per-s", type=float, default=200.0)
    parser.add_argument("--max-current-a", type=float, default=2.0)
    parser.add_argument("--limit-topic", default="",
                        help="declare --max-current-a here, latched ('' = declare nothing)")
    parser.add_argument("--log", default="", help="CSV log of every applied current")
    args = parser.parse_args()
    stop = [False]

    def request_stop(signum: int, frame: object) -> None:
        stop[0] = True

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, request_stop)
    log = open(args.log, "w", buffering=1) if args.log else None  # noqa: SIM115
    node = StandInDriver(args.command_topic, args.current_topic, args.tau_s, args.dt_s,
                         args.drop_every, time_mode=args.time_mode,
                         command_timeout_s=args.command_timeout_s,
                         slew_a_per_s=args.slew_a_per_s, max_current_a=args.max_current_a,
                         limit_topic=args.limit_topic, log=log)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop[0] and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
        node.stop()
        deadline = time.monotonic() + STOP_RAMP_MAX_S
        while node.current > 0.0 and time.monotonic() < deadline and rclpy.ok():
            executor.spin_once(timeout_sec=0.005)  # real time: the timer ramps
        node.pub.wait_for_all_acked(Duration(seconds=0.05))
        node.write("exit")
    except ExternalShutdownException:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        if log is not None:
            log.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
