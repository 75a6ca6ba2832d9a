"""The report in a real browser: headless Chromium loads a report of a real simulate run and of
every kind of output folder, and the test checks what a reader would get — no console errors or
uncaught exceptions, every figure present, decoded and non-blank, the animation running, and no
request leaving the file (Chromium also runs with a proxy to nowhere and no name resolution).

Skipped only when no Chromium is installed; with FASTBOWL_REQUIRE_BROWSER=1 (set by .ci/run,
which installs Debian's `chromium`) a missing Chromium is a failure instead.
"""

import os

import pytest

from fastbowl.report.browser import CANDIDATES, find_chromium, open_page

EXPECTED_FIGURES = ["filmstrip", "joint angles", "joint torques", "ground reaction", "activations",
                    "animation anim0", "runup curve"]


@pytest.fixture(scope="module")
def page(full_report, tmp_path_factory):
    if find_chromium() is None:
        reason = ("no Chromium on PATH (tried " + ", ".join(CANDIDATES) + "); install Debian's "
                  "`chromium` (apt-get install -y chromium) to run the browser test")
        if os.environ.get("FASTBOWL_REQUIRE_BROWSER") == "1":
            pytest.fail(reason + " - FASTBOWL_REQUIRE_BROWSER=1 requires it")
        pytest.skip(reason)
    rep = open_page(full_report, settle_s=1.5, screenshot=True)
    shot = tmp_path_factory.mktemp("browser") / "report.png"
    shot.write_bytes(rep.screenshot)
    print(f"screenshot: {shot}")
    return rep


def test_loads_without_errors(page):
    assert page.loaded
    assert page.errors() == []
    assert page.exceptions == []
    assert page.page["title"] == "fastbowl report"


def test_no_request_leaves_the_file(page):
    assert page.requests, "no requests were recorded at all: the network log is not working"
    assert page.requests[0] == page.url
    for url in page.requests:
        assert url == page.url or url.startswith("data:"), url[:80]
    assert page.failed == []
    assert page.page["scripts_with_src"] == 0 and page.page["links"] == 0


def test_every_figure_present_and_not_blank(page):
    assert [f["name"] for f in page.figures] == EXPECTED_FIGURES
    for f in page.figures:
        assert f["complete"] and f["w"] > 100 and f["h"] > 100, f
        assert f["shown_w"] > 100 and f["shown_h"] > 100, f          # laid out, not hidden
        # share of pixels unlike the background: the sparsest (a stick figure on its canvas) ~1 %
        assert f["ink"] > 0.003, f
        if f["tag"] == "img":
            assert f["src_scheme"] == "data"


def test_animation_runs(page):
    labels = page.page["anim_labels"]
    assert len(labels) == 1
    assert labels[0].startswith("t = ") and labels[0] != "t = 0 ms", labels


def test_screenshot_not_blank(page):
    import io

    from PIL import Image, ImageStat

    img = Image.open(io.BytesIO(page.screenshot)).convert("L")
    assert img.size[0] >= 1000 and img.size[1] > 3000          # the whole page, not the viewport
    assert ImageStat.Stat(img).stddev[0] > 10
