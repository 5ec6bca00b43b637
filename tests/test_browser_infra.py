"""The browser fixture itself (tests/browser.py): images, the console, screenshots, no network."""
import base64
import http.server
import io
import threading
import urllib.request

import pytest
from matplotlib.figure import Figure

from browser import console_errors, images_decoded, open_file, png_is_not_blank, screenshot, set_offline

BROKEN = "data:image/png;base64," + base64.b64encode(b"not a png").decode()


def png_data_uri():
    fig = Figure(figsize=(4, 3), dpi=80)
    ax = fig.add_subplot()
    ax.plot([0, 1, 2, 3], [0, 1, 0, 1], lw=3)
    ax.set_title("embedded")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def write_page(tmp_path, body, name="page.html"):
    path = tmp_path / name
    path.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>t</title></head>"
                    f"<body>{body}</body></html>", encoding="utf-8")
    return path


def test_images_console_and_screenshot(browser, tmp_path):
    page = write_page(tmp_path, f"<h1>report</h1><img src='{png_data_uri()}' alt='figure'>"
                                f"<img src='{BROKEN}' alt='broken'>"
                                "<script>console.error('from the page')</script>")
    open_file(browser, page)
    assert browser.title == "t"
    assert browser.execute_script("return [innerWidth, innerHeight]") == [1600, 1000]
    assert images_decoded(browser) == [{"src": BROKEN[:60], "alt": "broken"}]
    messages = [e["message"] for e in console_errors(browser)]
    assert any("from the page" in m for m in messages), messages
    assert console_errors(browser) == []  # reading the log emptied it

    shot = screenshot(browser, tmp_path / "page.png")
    from matplotlib.image import imread
    assert imread(str(shot)).shape[:2] == (1000, 1600)
    assert png_is_not_blank(shot)
    open_file(browser, write_page(tmp_path, "", "blank.html"))
    assert not png_is_not_blank(screenshot(browser, tmp_path / "blank.png"))


class _Counting(http.server.BaseHTTPRequestHandler):
    hits = []

    def do_GET(self):
        self.hits.append(self.path)
        self.send_response(200)
        self.send_header("Access-Control-Allow-Origin", "*")
        self.send_header("Content-Length", "2")
        self.end_headers()
        self.wfile.write(b"ok")

    def log_message(self, *args):
        pass


@pytest.fixture
def loopback_server():
    """A server on 127.0.0.1 that counts its requests: a page that reached it was not offline."""
    _Counting.hits = []
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Counting)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    with urllib.request.urlopen(url + "probe", timeout=5) as r:  # it answers outside the browser
        assert r.read() == b"ok"
    try:
        yield url, _Counting.hits
    finally:
        server.shutdown()
        server.server_close()


FETCH = """const done = arguments[arguments.length - 1];
fetch(arguments[0]).then((r) => done('ok ' + r.status), (e) => done('failed: ' + e));"""


def failed_loads(browser):
    return [e["message"] for e in console_errors(browser) if e["source"] == "network"]


def test_network_is_blocked(browser, tmp_path, loopback_server):
    url, hits = loopback_server
    open_file(browser, write_page(tmp_path, "<p>offline</p>"))
    # Each layer alone stops both requests (the CORS header lets a fetch that arrives succeed):
    # DevTools' offline emulation, then the dead proxy without it.
    for offline, error in ((True, "net::ERR_INTERNET_DISCONNECTED"), (False, "net::ERR_PROXY_CONNECTION_FAILED")):
        set_offline(browser, offline)
        for target in ("https://example.com/", url + "page"):
            assert browser.execute_async_script(FETCH, target).startswith("failed: TypeError")
        failed = failed_loads(browser)
        assert any(m.startswith("https://example.com/") and error in m for m in failed), failed
        assert any(m.startswith(url) and error in m for m in failed), failed
    assert hits == ["/probe"]
    set_offline(browser)
    # the page's own file: URL still loads
    open_file(browser, write_page(tmp_path, "<p id='x'>still here</p>", "again.html"))
    assert browser.find_element("id", "x").text == "still here"
