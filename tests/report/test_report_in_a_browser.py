"""report.html in a real browser (headless Chromium, 1280 x 800, a laptop's first screen): it
renders, logs no console error, every figure decodes, and the headline with the four loading
measures is inside the first screen. Skipped where no Chromium is installed (Debian:
``apt-get install chromium-headless-shell``); the HTML-parsing tests run everywhere.

Set BACKHAND_SCREENSHOT=FILE.png to keep the first screen's picture."""

import io
import os
import shutil

import pytest
from browser import find_browser, render
from PIL import Image

from backhand.report.run_folder import write_outputs

BROWSER = find_browser()
WIDTH, HEIGHT = 1280, 800

FIRST_SCREEN = {
    "headline_bottom": "document.querySelector('table.headline').getBoundingClientRect().bottom",
    "headline_rows": "document.querySelectorAll('table.headline tr[data-measure]').length",
    "title": "document.querySelector('h1').textContent",
    "images": "Array.from(document.images).map(i => [i.dataset.figure, i.complete && i.naturalWidth > 0])",
    "figures_top": "document.getElementById('figures').getBoundingClientRect().top",
    "scroll_height": "document.documentElement.scrollHeight",
    "folded_open": "Array.from(document.querySelectorAll('details')).filter(d => d.open).length",
    "page_width": "document.documentElement.scrollWidth",
}


@pytest.mark.skipif(BROWSER is None, reason="no Chromium here (apt-get install chromium-headless-shell)")
def test_the_report_renders_with_the_headline_in_the_first_screen(short_run, tmp_path):
    _, result = short_run
    write_outputs(result, tmp_path)
    seen = render(BROWSER, tmp_path / "report.html", FIRST_SCREEN, WIDTH, HEIGHT)
    assert seen.console_errors == []
    assert seen.values["title"].startswith("backhand: trial 36")
    assert seen.values["headline_rows"] == 4
    assert 0 < seen.values["headline_bottom"] <= HEIGHT  # the four measures without scrolling
    images = seen.values["images"]
    assert len(images) >= 5 and all(ok for _, ok in images)
    assert seen.values["folded_open"] == 0
    assert seen.values["page_width"] <= WIDTH  # no sideways scrolling
    with Image.open(io.BytesIO(seen.screenshot_png)) as shot:
        assert shot.size == (WIDTH, HEIGHT)
        # the headline block's background, drawn inside the first screen
        assert (245, 249, 252) in {colour for _, colour in shot.convert("RGB").getcolors(1 << 20)}
    keep = os.environ.get("BACKHAND_SCREENSHOT")
    if keep:
        with open(keep, "wb") as handle:
            handle.write(seen.screenshot_png)
        print({k: v for k, v in seen.values.items() if k != "images"})


def test_no_browser_is_a_clean_skip(monkeypatch):
    monkeypatch.setenv("BACKHAND_BROWSER", "/nonexistent/chromium")
    assert find_browser() is None
    monkeypatch.delenv("BACKHAND_BROWSER")
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert find_browser() is None
