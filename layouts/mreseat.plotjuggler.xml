<?xml version='1.0' encoding='UTF-8'?>
<!-- mreseat: the plots of a recorded graph run (an MCAP bag of bags/) or of a live graph
     (PlotJuggler's ROS 2 Topic Subscriber): the plots of layouts/mreseat.foxglove.json;
     PlotJuggler has no diagnostics panel, so the plant's /diagnostics counters are a plot
     (PlotJuggler names them /diagnostics/<hardware_id>/<status name>/<key>: the status
     name is the node's full name, /plant, hence the double slash).
     Load the data first (File -> Load data -> bags/<run>/<run>.mcap), then this layout
     (File -> Load layout); docs/node_graph.md, "Watching a run". -->
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab tab_name="mreseat" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.2;0.2;0.2;0.2;0.2" count="5">
     <DockArea name="head, seat and floor acceleration [m/s^2]">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="3" bottom="-3"/>
       <limitY/>
       <curve name="/head/accel/accel/linear/z" color="#d62728"/>
       <curve name="/seat/accel/accel/linear/z" color="#1f77b4"/>
       <curve name="/floor/accel/accel/linear/z" color="#7f7f7f"/>
      </plot>
     </DockArea>
     <DockArea name="coil current: command vs measured [A]">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="2.1" bottom="-0.1"/>
       <limitY/>
       <curve name="/coil/current_cmd/data" color="#ff7f0e"/>
       <curve name="/coil/current/data" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="MRE deflection [mm] (limit +-7.5 mm = 30 % strain of the 25 mm gap)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="8" bottom="-8"/>
       <limitY/>
       <curve name="mre_deflection_mm" color="#9467bd"/>
       <curve name="mre_limit_mm" color="#bcbd22"/>
       <curve name="mre_limit_neg_mm" color="#bcbd22"/>
      </plot>
     </DockArea>
     <DockArea name="plant /diagnostics: deadline misses, late commands, bad messages">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="1" bottom="0"/>
       <limitY/>
       <curve name="/diagnostics/mreseat//plant/deadline_misses" color="#d62728"/>
       <curve name="/diagnostics/mreseat//plant/late_commands" color="#ff7f0e"/>
       <curve name="/diagnostics/mreseat//plant/bad_messages" color="#8c564b"/>
      </plot>
     </DockArea>
     <DockArea name="seat velocity and relative velocity seat - floor [m/s]">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="0.2" bottom="-0.2"/>
       <limitY/>
       <curve name="/suspension/state/points[0]/velocities[1]" color="#1f77b4"/>
       <curve name="relative_velocity_m_s" color="#17becf"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <Plugins>
  <plugin ID="DataLoad MCAP"/>
  <plugin ID="ROS2 Topic Subscriber"/>
 </Plugins>
 <previouslyLoaded_Datafiles/>
 <customMathEquations>
  <snippet name="mre_deflection_mm">
   <global></global>
   <function>return 1000 * (value - v1)</function>
   <linked_source>/suspension/state/points[0]/positions[2]</linked_source>
   <additional_sources>
    <v1>/suspension/state/points[0]/positions[0]</v1>
   </additional_sources>
  </snippet>
  <snippet name="mre_limit_mm">
   <global></global>
   <function>return 7.5</function>
   <linked_source>/suspension/state/points[0]/positions[2]</linked_source>
   <additional_sources/>
  </snippet>
  <snippet name="mre_limit_neg_mm">
   <global></global>
   <function>return -7.5</function>
   <linked_source>/suspension/state/points[0]/positions[2]</linked_source>
   <additional_sources/>
  </snippet>
  <snippet name="relative_velocity_m_s">
   <global></global>
   <function>return value - v1</function>
   <linked_source>/suspension/state/points[0]/velocities[1]</linked_source>
   <additional_sources>
    <v1>/suspension/state/points[0]/velocities[0]</v1>
   </additional_sources>
  </snippet>
 </customMathEquations>
 <snippets/>
</root>
