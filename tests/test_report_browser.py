"""The report of a recorded bag and a saved offline run, rendered in headless Chromium.

Debian's ``chromium`` (``/usr/bin/chromium``, or ``$MRESEAT_CHROMIUM``) driven by Playwright
(``executable_path``: Playwright downloads no browser). One browser start: the page is
opened from its file with every request watched; each table and figure must be laid out
(non-zero size), each image decoded (``naturalWidth > 0``), the console free of errors, no
request may leave the file, and a screenshot is saved next to the report
(``report.png``). ``.ci/run`` installs ``chromium`` when it is missing and CI runs as root.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
from _report_bags import offline_run, write_graph_bag

from mreseat.cli import main
from mreseat_plant.simulation.saved import save_run

CHROMIUM = os.environ.get("MRESEAT_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]

_PAGE_CHECK = """() => {
  const box = (e) => { const r = e.getBoundingClientRect(); return [r.width, r.height]; };
  return {
    tables: [...document.querySelectorAll('table.data')].map(t => ({
      id: t.closest('div').previousElementSibling.id, size: box(t),
      rows: t.tBodies[0].rows.length})),
    images: [...document.images].map(i => ({
      id: i.closest('figure').id, size: box(i), natural: i.naturalWidth,
      complete: i.complete})),
    flags: document.querySelector('#flags').innerText,
    external: [...document.querySelectorAll('[src],[href]')]
      .map(e => e.getAttribute('src') || e.getAttribute('href'))
      .filter(u => !u.startsWith('data:') && !u.startsWith('#')),
  };
}"""


def test_report_renders_in_headless_chromium(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    if not Path(CHROMIUM).is_file():
        pytest.skip(f"no Chromium at {CHROMIUM} (Debian: apt-get install chromium; "
                    ".ci/run installs it as root)")
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright is a dev dependency (pip install -e .[dev])")
    bag = write_graph_bag(tmp_path / "rig_passive", offline_run(0.0), gap=(700, 703))
    saved = save_run(offline_run(2.0), tmp_path / "offline_2A.npz", {"controller": "passive"})
    assert main(["report", str(saved), str(bag), "--out", str(tmp_path / "out"),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    report = Path(doc["html"])
    assert report == tmp_path / "out" / "report.html"
    assert Path(doc["markdown"]).is_file()
    assert doc["reference"] == "rig_passive"  # the passive 0 A run, though listed second
    assert [r["run"] for r in doc["runs"]] == ["offline_2A", "rig_passive"]
    html = report.read_text(encoding="utf-8")
    assert "http://" not in html
    assert "https://" not in html
    errors: list[str] = []
    requests: list[str] = []
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=CHROMIUM, args=FLAGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("request", lambda r: requests.append(r.url))
            page.goto(report.as_uri(), wait_until="load")
            found = page.evaluate(_PAGE_CHECK)
            page.screenshot(path=str(report.with_suffix(".png")), full_page=True)
        finally:
            browser.close()
    assert not errors, errors
    assert requests == [report.as_uri()], requests  # the page and nothing else
    assert found["external"] == []
    tables = {t["id"]: t for t in found["tables"]}
    assert set(tables) == {"runs", "iso", "comparison", "diagnostics-1"}, tables
    for table in found["tables"]:
        assert min(table["size"][0] - 100, table["size"][1] - 20) > 0, table
    assert tables["iso"]["rows"] == 6  # 2 runs x floor, seat, head
    assert tables["runs"]["rows"] == tables["comparison"]["rows"] == 2
    figures = {i["id"] for i in found["images"]}
    assert figures == {"time-0", "time-1", "bands", "transmissibility", "currents", "strain"}
    for image in found["images"]:
        assert image["complete"], image
        assert image["natural"] > 300, image
        assert min(image["size"][0] - 300, image["size"][1] - 100) > 0, image
    assert "abnormal finding" in found["flags"]
    assert "WARN" in found["flags"]
    assert "3 suspension/state messages lost" in found["flags"]
    shot = report.with_suffix(".png")
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert shot.stat().st_size > 50_000
