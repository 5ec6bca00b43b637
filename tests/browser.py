"""Browser tests: a headless Chromium that cannot reach the network, and helpers to check a page.

The `browser` fixture (registered in conftest.py) starts Debian's chromium through its
chromium-driver (scripts/ensure-system.sh installs both as root), a fresh browser and profile
per test, and skips with the reason when either is missing. Selenium Manager is never run:
the driver's path is given, SE_OFFLINE is set, and the fixture makes a call to it fail.

The network is blocked three ways; file: and data: URLs still load, and nothing else does:
- DevTools' Network.emulateNetworkConditions offline, on the driver's tab (net::ERR_INTERNET_DISCONNECTED);
- every request of the browser goes to a proxy on a closed loopback port, loopback included
  (net::ERR_PROXY_CONNECTION_FAILED);
- every host name resolves to nothing (--host-resolver-rules), and WebRTC sends no UDP of its own.

A page opened from file: has the origin "null" here as in a user's browser: it cannot fetch()
other files, so what it needs must be inside it (data: URIs, inline scripts).
"""
import shutil
from pathlib import Path

import pytest

WINDOW = (1600, 1000)
# A port nothing listens on (discard); on loopback, so a refused connection is all it costs.
DEAD_PROXY = "http://127.0.0.1:9"
PAGE_LOAD_SECONDS = 30
SCRIPT_SECONDS = 10

CHROMIUM_ARGS = [
    "--headless=new",
    "--no-sandbox",                 # root in a container: no user namespaces for the sandbox
    "--disable-dev-shm-usage",      # /dev/shm may be small in a container: use /tmp
    f"--window-size={WINDOW[0]},{WINDOW[1]}",
    "--hide-scrollbars",
    f"--proxy-server={DEAD_PROXY}",
    "--proxy-bypass-list=<-loopback>",  # loopback through the dead proxy too (else it bypasses)
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--force-webrtc-ip-handling-policy=disable_non_proxied_udp",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-domain-reliability",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--no-first-run",
    "--no-default-browser-check",
]


def find_chromium():
    """(chromium, chromedriver) paths, or a reason why the browser tests cannot run."""
    chromium = shutil.which("chromium")
    driver = shutil.which("chromedriver")
    missing = [name for name, path in (("chromium", chromium), ("chromedriver", driver)) if not path]
    if missing:
        return None, (f"{' and '.join(missing)} not found: the browser tests need Debian's chromium "
                      "and chromium-driver (scripts/ensure-system.sh installs them as root)")
    return (chromium, driver), None


def set_offline(driver, offline=True):
    """DevTools' network emulation on the current tab: offline, or back to no emulation."""
    driver.execute_cdp_cmd("Network.enable", {})  # the emulation takes effect only with it
    driver.execute_cdp_cmd("Network.emulateNetworkConditions",
                           {"offline": offline, "latency": 0, "downloadThroughput": -1,
                            "uploadThroughput": -1})


def start_chromium(chromium, chromedriver):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in CHROMIUM_ARGS:
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(executable_path=chromedriver))
    try:
        driver.set_page_load_timeout(PAGE_LOAD_SECONDS)
        driver.set_script_timeout(SCRIPT_SECONDS)
        set_offline(driver)
        # the window's 1600x1000 holds a browser frame even headless: the page gets all of it
        driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                               {"width": WINDOW[0], "height": WINDOW[1], "deviceScaleFactor": 1,
                                "mobile": False})
    except BaseException:
        driver.quit()
        raise
    return driver


def _no_selenium_manager(*args, **kwargs):
    raise AssertionError("Selenium Manager was called: it would look for a driver on the network")


@pytest.fixture
def browser(monkeypatch):
    """A headless Chromium WebDriver, a 1600x1000 page, offline, with the console log kept."""
    pytest.importorskip("selenium", reason="selenium is not installed (pip install '.[test]')")
    paths, reason = find_chromium()
    if paths is None:
        pytest.skip(reason)
    from selenium.webdriver.common.selenium_manager import SeleniumManager

    monkeypatch.setenv("SE_OFFLINE", "true")
    monkeypatch.setenv("SE_AVOID_STATS", "true")
    monkeypatch.setattr(SeleniumManager, "binary_paths", _no_selenium_manager)
    # Selenium reaches chromedriver on localhost: never through a proxy of the environment.
    for name in ("http_proxy", "https_proxy", "HTTP_PROXY", "HTTPS_PROXY"):
        monkeypatch.delenv(name, raising=False)
    driver = start_chromium(*paths)
    try:
        yield driver
    finally:
        driver.quit()


def open_file(driver, path):
    """Load a local file as a user would open it (a file: URL); returns when it has loaded."""
    driver.get(Path(path).resolve().as_uri())


def console_errors(driver):
    """The console's SEVERE entries since the last call (reading the log empties it): dicts
    with level, message, source ('console-api', 'javascript', 'network', ...) and timestamp."""
    return [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]


_IMAGES_JS = """
return Array.from(document.images, (img) => ({
  src: img.currentSrc || img.getAttribute('src') || '', alt: img.alt,
  complete: img.complete, naturalWidth: img.naturalWidth}));
"""


def images_decoded(driver, prefix=60):
    """The <img> elements that did not decode (complete and naturalWidth > 0 is decoded): a list
    of {'src': the first `prefix` characters of its source, 'alt': ...}; empty when all did.
    An image with loading="lazy" outside the window has not loaded and is listed."""
    return [{"src": img["src"][:prefix], "alt": img["alt"]}
            for img in driver.execute_script(_IMAGES_JS)
            if not (img["complete"] and img["naturalWidth"] > 0)]


def screenshot(driver, path):
    """A PNG of what the window shows (1600x1000 pixels) at `path`; returns the path."""
    path = Path(path)
    if not driver.save_screenshot(str(path)):
        raise RuntimeError(f"the screenshot to {path} failed")
    return path


def png_is_not_blank(path, min_std=0.005):
    """True when the PNG's pixels vary (standard deviation of its RGB values, 0..1, above
    `min_std`): a page that rendered something, not one plain colour. A blank page gives 0,
    one 320x240 figure on a white 1600x1000 page about 0.04."""
    from matplotlib.image import imread  # a PNG as floats in 0..1 (Pillow, matplotlib's dependency)

    rgb = imread(str(path))[..., :3]
    return float(rgb.std()) > min_std
