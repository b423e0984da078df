#!/usr/bin/env python3
"""The page at `/` in a real browser: headless Chromium driven by selenium.

`.ci/browser` starts the server and runs this with its address. One browser
session walks the page as a user would and checks, in order:

1. it loads and refreshes every view with no error in the browser's log;
2. every control has a <label>, every button a text;
3. a change of roughness typed from the keyboard changes the BRDF curve (and
   the log axis redraws it without a request), and the picture's pixels (a
   server without POST /v1/render fails this check; CI_BROWSER_REQUIRE_RENDER=0
   lets the page's placeholder stand in, for a server older than the render);
4. every option of every select (the long ones sampled) refreshes every view
   without an error;
5. the multi-angle values on the page equal /v1/multiangle's answer to the
   request this script builds from the controls itself;
6. the downloads arrive as files: the CGATS of the colour, whose L* is the
   page's; the curve's .npy, one value per direction plotted; the request as
   JSON and as a curl command, equal to the one this script builds; the PNG
   when there is a picture;
7. an error answer is shown next to the control of its field (the view's
   status links to it), and goes away once the value is fixed;
8. an ink added in the ink editor, with a separation uploaded (a greyscale
   PNG this script writes: black and white quarters across), changes the
   picture's pixels against the same ink without it; the picture's plan
   counts its coverage_combinations and the render request downloaded as
   JSON carries the separation as `artwork`; a PNG in colour is the API's
   422, shown next to the upload, and gone once the separation is cleared;
9. an ink's coverage, typed, changes the multi-angle values (which equal
   /v1/multiangle's answer to the request downloaded as JSON), a coverage out
   of range is the API's error next to that ink's coverage box, and an
   absorbing layer added under the varnish changes the values too;
10. an instrument's CGATS export (tests/data/multi-angle-export.cgats)
   uploaded to the fit and fitted with the default free parameters (the metal
   and m) shows six residual rows, gold (au) as the metal, and the ΔE00 max
   that /v1/fit answers this script's own request (equal to the one the page
   sent, downloaded as JSON and as curl); the chart has the eight predicted
   angles (5° and 10° marked) and the six measured; "Use the fitted scene"
   then loads gold and the fitted m into the controls, the picture's pixels
   change and the multi-angle swatches are the fit's predictions;
11. a broken CGATS file is the API's 422 next to the upload, and the metal
   freed with the n/κ scales the API's 422 next to the free parameters, each
   gone once the input is changed;
and saves a screenshot (with one ink and its separation, and a fit of the
export) (docs/page.png by default). After every check the browser's log must
hold no error but the failed requests the check expects (the 404 of an absent
/v1/render; the 422 answers of the error checks).

Prints one line per check and closes with "browser: N passed, N failed,
N skipped"; exits 1 if any check failed.
"""

import argparse
import base64
import json
import os
import shutil
import struct
import sys
import tempfile
import time
import urllib.error
import urllib.request
import zlib

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

# A refresh computes four views on a busy two-core machine: generous.
REFRESH_TIMEOUT_S = 60
# A fit of the export among every metal takes the debug build seconds; the
# server's own time limit is 60 s.
FIT_TIMEOUT_S = 90
# The instrument's export the fit checks upload.
EXPORT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "tests", "data", "multi-angle-export.cgats"))
# The page shows CIELAB with two decimals.
SHOWN_DECIMALS = 2


class CheckFailed(Exception):
    pass


class Skipped(Exception):
    pass


def ensure(condition, message):
    if not condition:
        raise CheckFailed(message)


def post(base, path, body, timeout=60):
    """POST `body` as JSON; (status, bytes of the answer)."""
    request = urllib.request.Request(
        base + path,
        data=json.dumps(body).encode(),
        headers={"Content-Type": "application/json"},
        method="POST",
    )
    try:
        with urllib.request.urlopen(request, timeout=timeout) as answer:
            return answer.status, answer.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def png(width, height, colour_type, pixel):
    """A PNG of 8-bit samples, `pixel(x, y)` the bytes of a pixel: colour
    type 0 (greyscale, one byte) or 2 (RGB, three), written with zlib."""

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    rows = b"".join(b"\x00" + b"".join(pixel(x, y) for x in range(width)) for y in range(height))
    header = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def wait_ready(base, timeout_s=30):
    """Until GET /readyz answers 200."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with urllib.request.urlopen(base + "/readyz", timeout=5) as answer:
                if answer.status == 200:
                    return
        except (urllib.error.URLError, ConnectionError):
            pass
        if time.monotonic() > deadline:
            raise SystemExit(f"browser: {base}/readyz did not answer 200 within {timeout_s} s")
        time.sleep(0.2)


def start_browser(work):
    """Headless Chromium with a fresh profile in `work`, saving downloads
    to `work`/downloads (returned with the driver)."""
    downloads = os.path.join(work, "downloads")
    os.makedirs(downloads)
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in [
        "--headless",
        "--no-sandbox",  # as root
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1440,1200",
        f"--user-data-dir={os.path.join(work, 'profile')}",
    ]:
        options.add_argument(flag)
    options.add_experimental_option(
        "prefs",
        {"download.default_directory": downloads, "download.prompt_for_download": False},
    )
    # Every console entry (the page's and the browser's own, e.g. a failed
    # request), read back with get_log("browser").
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    # The Debian driver: a path given, so selenium fetches none of its own.
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    driver.execute_cdp_cmd("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": downloads})
    return driver, downloads


class Page:
    """The page in the browser, with what the checks read and do."""

    def __init__(self, driver, base):
        self.driver = driver
        self.base = base

    def el(self, id_):
        return self.driver.find_element(By.ID, id_)

    def updates(self):
        return int(self.driver.find_element(By.TAG_NAME, "body").get_attribute("data-updates"))

    def wait_refreshed(self, after):
        """Until a refresh later than the `after`-th has completed."""
        body = self.driver.find_element(By.TAG_NAME, "body")
        WebDriverWait(self.driver, REFRESH_TIMEOUT_S).until(
            lambda _: int(body.get_attribute("data-updates")) > after and body.get_attribute("data-busy") == "false",
            f"no refresh after #{after} within {REFRESH_TIMEOUT_S} s",
        )

    def change(self, act):
        """Does `act` (which changes controls), then waits for the refresh."""
        before = self.updates()
        act()
        self.wait_refreshed(before)

    def type_into(self, id_, text):
        """Replaces the value of input `id_` by typing, as from a keyboard."""
        box = self.el(id_)
        box.send_keys(Keys.CONTROL, "a")
        box.send_keys(text)

    def card_state(self, view):
        return self.el(f"{view}-card").get_attribute("data-state")

    def curve(self):
        return self.driver.find_element(By.CSS_SELECTOR, "#brdf-chart path.curve").get_attribute("d")

    def picture_pixels(self, keep):
        """The picture's RGBA pixels, kept in the page under `keep`; with a
        previous `keep` given as well, the number of pixels that differ."""
        return self.driver.execute_script(
            """
            const img = document.getElementById("render-img");
            if (img.hidden || !img.naturalWidth) return null;
            const c = document.createElement("canvas");
            c.width = img.naturalWidth;
            c.height = img.naturalHeight;
            const g = c.getContext("2d");
            g.drawImage(img, 0, 0);
            const data = g.getImageData(0, 0, c.width, c.height).data;
            window[arguments[0]] = data;
            let lit = 0;
            for (let i = 0; i < data.length; i += 4) if (data[i] + data[i + 1] + data[i + 2] > 0) lit++;
            const before = arguments[1] && window[arguments[1]];
            let changed = null;
            if (before) {
              changed = 0;
              for (let i = 0; i < data.length; i += 4)
                if (data[i] !== before[i] || data[i + 1] !== before[i + 1] || data[i + 2] !== before[i + 2]) changed++;
            }
            return {lit, changed, pixels: data.length / 4};
            """,
            keep[0],
            keep[1] if len(keep) > 1 else None,
        )

    def value(self, id_):
        return self.el(id_).get_attribute("value")

    def ink_key(self, i):
        """The id prefix of the page's `i`-th ink (0 first)."""
        return self.driver.find_elements(By.CSS_SELECTOR, "#inks > li")[i].get_attribute("id")

    def multiangle_lab(self):
        return [
            [shown_number(item.find_element(By.CLASS_NAME, f"lab-{n}").text) for n in "lab"]
            for item in self.driver.find_elements(By.CSS_SELECTOR, "#multiangle-swatches li")
        ]

    def views_ready(self, views):
        for view in views:
            ensure(self.card_state(view) == "ready", f"{view} is {self.card_state(view)}: {self.el(view + '-status').text}")

    def number(self, id_):
        return float(self.value(id_))

    def choose_fit_file(self, path):
        """Picks `path` in the fit's file input, as a user would, and waits
        until the page has read it (or said it cannot)."""
        self.el("fit-file").send_keys(path)
        name = os.path.basename(path)
        WebDriverWait(self.driver, 10).until(
            lambda _: name in self.el("fit-file-name").text or self.el("fit-card").get_attribute("data-state") == "error",
            f"the page did not read {name}",
        )

    def fit(self):
        """Clicks Fit and waits for the answer (or an error): the card's state."""
        self.el("fit-run").click()
        card = self.el("fit-card")
        WebDriverWait(self.driver, FIT_TIMEOUT_S).until(
            lambda _: card.get_attribute("data-state") in ("ready", "error"),
            f"no fit within {FIT_TIMEOUT_S} s: {self.el('fit-status').text}",
        )
        return card.get_attribute("data-state")

    def fit_request(self, measurements):
        """The /v1/fit request the controls stand for, built here: the scene
        of the multi-angle request (its light at 45°), the free parameters
        checked and shown, `measurements`, and no illuminant or observer
        (this script never sets them on a page it fits from)."""
        scene = self.multiangle_request()
        del scene["illuminant"], scene["observer"]
        boxes = self.driver.find_elements(By.CSS_SELECTOR, "#fit-free input[type=checkbox]")
        free = [b.get_attribute("value") for b in boxes if b.is_selected() and b.is_displayed()]
        return {"scene": scene, "free": free, "measurements": measurements}

    def multiangle_request(self):
        """The /v1/multiangle request the controls stand for, built here from
        the controls' values (not taken from the page's script)."""
        material = self.value("material")
        if material == "constant":
            material = {"n": self.number("n"), "k": self.number("k")}
        else:
            material = {"metal": material}
        if self.value("roughness-kind") == "isotropic":
            roughness = {"m": self.number("m")}
        else:
            roughness = {
                "m_parallel": self.number("m-par"),
                "m_perpendicular": self.number("m-perp"),
                "stroke_azimuth_deg": self.number("stroke"),
            }
        varnish = {"index": self.number("varnish-index")} if self.el("varnish-on").is_selected() else None
        light_type = self.value("light-type")
        if light_type == "extended":
            half = self.number("half-width")
            light = {"type": "extended", "incidence_range_deg": [45 - half, 45 + half], "weighting": self.value("weighting")}
        elif light_type == "point":
            light = {"type": "point", "distance": self.number("distance"), "sample_radius": self.number("sample-radius")}
        else:
            light = {"type": "collimated"}
        return {
            "material": material,
            "roughness": roughness,
            "varnish": varnish,
            "model": self.value("model"),
            "light": light,
            "illuminant": self.value("illuminant"),
            "observer": self.value("observer"),
        }


def shown_number(text):
    return float(text.replace("\u2212", "-"))


def close_to_shown(shown, exact):
    """`shown` is `exact` to the page's decimals (half a unit of the last
    place, and a hair for the binary value)."""
    return abs(shown - exact) <= 0.5 * 10 ** -SHOWN_DECIMALS + 1e-9


def close_to_printed(text, exact):
    """`text` (a number as printed) is `exact` to its own decimals."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return abs(shown_number(text) - exact) <= 0.5 * 10**-decimals + 1e-12


def severe(entries, allowed):
    """The error entries of the browser's log but those `allowed(entry)`."""
    return [e for e in entries if e["level"] == "SEVERE" and not allowed(e)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("base", help="the server, e.g. http://127.0.0.1:8080")
    parser.add_argument("--screenshot", default="docs/page.png")
    args = parser.parse_args()
    base = args.base.rstrip("/")
    require_render = os.environ.get("CI_BROWSER_REQUIRE_RENDER", "1") == "1"
    wait_ready(base)

    # The browser's profile and downloads, removed at the end.
    work = tempfile.mkdtemp(prefix="glint-browser-")
    driver, downloads = start_browser(work)
    page = Page(driver, base)
    results = {"passed": 0, "failed": 0, "skipped": 0}
    state = {"render": False, "absent_render": lambda e: False}

    def check(name, fn, expected_statuses=()):
        """Runs check `fn`; then the browser's log must hold no error but a
        failed request answered with one of `expected_statuses` or the 404
        of an absent /v1/render."""
        started = time.monotonic()
        try:
            fn()
            expected = lambda e: e["source"] == "network" and any(f" {s} " in e["message"] for s in expected_statuses)  # noqa: E731
            errors = severe(driver.get_log("browser"), lambda e: expected(e) or state["absent_render"](e))
            ensure(not errors, f"errors in the browser's log: {errors}")
            results["passed"] += 1
            print(f"ok   {name} ({time.monotonic() - started:.1f} s)", flush=True)
        except Skipped as e:
            results["skipped"] += 1
            print(f"skip {name}: {e}", flush=True)
        except Exception as e:  # noqa: BLE001 - any failure of a check is reported, then the next runs
            results["failed"] += 1
            print(f"FAIL {name}: {type(e).__name__}: {e}", flush=True)

    def loads_without_console_errors():
        driver.get(base + "/")
        page.wait_refreshed(0)
        # Whether this server has /v1/render: asked with the page's own
        # request, so that an incompatible body shows as a failure, not as
        # an absent route.
        status, answer = post(base, "/v1/render", driver.execute_script("return requests().render"))
        state["render"] = status == 200
        if status != 200:
            code = json.loads(answer or b"{}").get("error", {}).get("code")
            ensure(status == 404 and code == "not_found", f"/v1/render answered {status}: {answer[:300]!r}")
        # While /v1/render is absent, the browser itself logs the page's
        # request to it as a failed resource (a 404), although the page
        # handles it: that entry, and only it, is allowed.
        state["absent_render"] = lambda e: (
            not state["render"] and e["source"] == "network" and "/v1/render" in e["message"] and " 404 " in e["message"]
        )
        for view in ["brdf", "color", "multiangle"]:
            ensure(page.card_state(view) == "ready", f"{view} is {page.card_state(view)}: {page.el(view + '-status').text}")
        if state["render"]:
            ensure(page.card_state("render") == "ready", f"render: {page.el('render-status').text}")
        else:
            ensure(page.card_state("render") == "unavailable", f"render is {page.card_state('render')}")
            ensure(page.el("render-placeholder").is_displayed(), "no placeholder for the picture")
            ensure("404" in page.el("render-placeholder").text, page.el("render-placeholder").text)
            ensure(not page.el("dl-png").is_enabled(), "a PNG download without a picture")
        shown_errors = [e.text for e in driver.find_elements(By.CSS_SELECTOR, ".field-error") if e.is_displayed()]
        ensure(not shown_errors, f"errors shown at the defaults: {shown_errors}")

    def every_control_has_a_label():
        unlabelled = driver.execute_script(
            """
            return [...document.querySelectorAll("input, select, textarea")]
              .filter((c) => !c.labels || c.labels.length === 0 || !c.labels[0].textContent.trim())
              .map((c) => c.id || c.outerHTML);
            """
        )
        ensure(not unlabelled, f"controls without a label: {unlabelled}")
        nameless = driver.execute_script(
            "return [...document.querySelectorAll('button')].filter((b) => !b.textContent.trim()).map((b) => b.id)"
        )
        ensure(not nameless, f"buttons without text: {nameless}")

    def roughness_changes_the_curve():
        curve = page.curve()
        ensure(curve.count("L") > 300, f"a curve of {curve.count('L')} segments")
        # The picture before, for the next check (kept in the page).
        state["picture_before"] = page.picture_pixels(["pictureBefore"]) if state["render"] else None
        # m 0.15 → 0.35, typed.
        page.change(lambda: page.type_into("m", "0.35"))
        ensure(page.card_state("brdf") == "ready", page.el("brdf-status").text)
        ensure(page.curve() != curve, "the curve did not change with the roughness")
        state["picture_after"] = page.picture_pixels(["pictureAfter", "pictureBefore"]) if state["render"] else None
        # The log axis redraws the same answer: another curve, no request.
        linear, updates = page.curve(), page.updates()
        page.el("log-scale").send_keys(Keys.SPACE)
        ensure(page.curve() != linear, "the log axis drew the same curve")
        ensure(page.updates() == updates and page.el("log-scale").is_selected(), "the log axis asked the server")
        page.el("log-scale").send_keys(Keys.SPACE)
        ensure(page.curve() == linear, "back on the linear axis, another curve")

    def roughness_changes_the_picture():
        # The pictures of the previous check, before and after the change.
        if not state["render"]:
            if require_render:
                raise CheckFailed("POST /v1/render answers 404 (CI_BROWSER_REQUIRE_RENDER=0 allows it)")
            raise Skipped("POST /v1/render answers 404 on this server (the placeholder is checked above)")
        before, after = state.get("picture_before"), state.get("picture_after")
        ensure(before and before["lit"] > 0, f"a black picture: {before}")
        ensure(after and after["changed"] > 0, f"the picture did not change with the roughness: {after}")

    def every_option_refreshes_without_an_error():
        # Each option of each select of the scene, one at a time from the
        # defaults, as a user might pick it: every view refreshes, none fails,
        # and the page logs nothing (a 404 of the absent /v1/render aside).
        views = ["brdf", "color", "multiangle"] + (["render"] if state["render"] else [])
        selects = ["material", "roughness-kind", "model", "light-type", "weighting", "illuminant", "observer", "tone-map"]
        for select_id in selects:
            select = Select(page.el(select_id))
            default = select.first_selected_option.get_attribute("value")
            options = [o.get_attribute("value") for o in select.options if o.get_attribute("value") != default]
            if len(options) > 3:
                # The first and the last two (for the material: a metal or
                # two and the constant index): the page sends any metal or
                # illuminant the same way, and the server's tests cover each.
                options = [options[0], options[-2], options[-1]]
            for option in options:
                if select_id == "weighting":
                    page.change(lambda: Select(page.el("light-type")).select_by_value("extended"))
                page.change(lambda: Select(page.el(select_id)).select_by_value(option))
                for view in views:
                    ensure(
                        page.card_state(view) == "ready",
                        f"{select_id} = {option}: {view} is {page.card_state(view)}: {page.el(view + '-status').text}",
                    )
                errors = severe(driver.get_log("browser"), state["absent_render"])
                ensure(not errors, f"{select_id} = {option}: errors in the browser's log: {errors}")
            page.change(lambda: Select(page.el(select_id)).select_by_value(default))
            if select_id == "weighting":
                page.change(lambda: Select(page.el("light-type")).select_by_value("collimated"))

    def multiangle_values_equal_the_api():
        # A scene off the defaults: copper, brushed, under D65 for the 10° observer.
        def act():
            Select(page.el("material")).select_by_value("cu")
            Select(page.el("roughness-kind")).select_by_value("brushed")
            page.type_into("stroke", "30")
            Select(page.el("illuminant")).select_by_value("D65")
            Select(page.el("observer")).select_by_value("CIE1964_10")

        page.change(act)
        ensure(page.card_state("multiangle") == "ready", page.el("multiangle-status").text)
        status, answer = post(base, "/v1/multiangle", page.multiangle_request())
        ensure(status == 200, f"/v1/multiangle answered {status}: {answer[:300]!r}")
        expected = json.loads(answer)
        items = driver.find_elements(By.CSS_SELECTOR, "#multiangle-swatches li")
        ensure(len(items) == len(expected["results"]), f"{len(items)} swatches for {len(expected['results'])} angles")
        for item, want in zip(items, expected["results"]):
            ensure(float(item.get_attribute("data-aspecular")) == want["aspecular_deg"], "the angles' order")
            for name, exact in zip("lab", want["lab"]):
                shown = shown_number(item.find_element(By.CLASS_NAME, f"lab-{name}").text)
                ensure(
                    close_to_shown(shown, exact),
                    f"γ {want['aspecular_deg']}°: {name}* shown {shown}, /v1/multiangle {exact}",
                )
        shown_flop = page.el("flop-index").text
        if expected["flop_index"] is None:
            ensure(shown_flop.startswith("undefined"), f"flop index shown {shown_flop!r}, /v1/multiangle null")
        else:
            flop = shown_number(shown_flop)
            ensure(close_to_shown(flop, expected["flop_index"]), f"flop index shown {flop}, /v1/multiangle {expected['flop_index']}")

    def download(button, filename):
        """Clicks `button` and returns the bytes of the file `filename` it
        saves. Chromium writes a .crdownload and may first reserve the final
        name as an empty file, so the file is read once it is there, not
        empty, and no .crdownload is left."""
        path = os.path.join(downloads, filename)
        if os.path.exists(path):
            os.remove(path)
        page.el(button).click()
        deadline = time.monotonic() + 30

        def complete():
            partial = any(f.endswith(".crdownload") for f in os.listdir(downloads))
            return os.path.exists(path) and os.path.getsize(path) > 0 and not partial

        while not complete():
            ensure(time.monotonic() < deadline, f"no {filename} within 30 s; in the folder: {os.listdir(downloads)}")
            time.sleep(0.1)
        with open(path, "rb") as f:
            return f.read()

    def downloads_arrive():
        # CGATS: one row for the spectrum's geometry, with the spectrum, and
        # the L* the page shows for it.
        text = download("dl-color-cgats", "glint-color.cgats").decode("utf-8")
        ensure(text.startswith("CGATS.17"), text[:200])
        lines = text.splitlines()
        fields = lines[lines.index("BEGIN_DATA_FORMAT") + 1].split()
        rows = lines[lines.index("BEGIN_DATA") + 1 : lines.index("END_DATA")]
        ensure(len(rows) == 1, f"{len(rows)} data rows for one geometry")
        ensure(any(f.startswith("SPECTRAL_NM_") for f in fields), f"no spectrum in {fields}")
        row = dict(zip(fields, rows[0].split()))
        shown = page.driver.execute_script(
            "return [...document.querySelectorAll('#color-values dt')]"
            ".find((dt) => dt.textContent === 'L* a* b*').nextElementSibling.textContent"
        )
        shown_l = shown_number(shown.split()[0])
        ensure(close_to_shown(shown_l, float(row["LAB_L"])), f"L* shown {shown_l}, in the CGATS file {row['LAB_L']}")
        # .npy: one BRDF per direction of the curve (whose θ = 0 is one point
        # for the scan's two azimuths), at one wavelength.
        npy = download("dl-brdf-npy", "glint-brdf.npy")
        ensure(npy.startswith(b"\x93NUMPY"), repr(npy[:20]))
        points = page.curve().count("L") + 1
        shape = f"'shape': ({points + 1}, 1)"
        ensure(shape.encode() in npy[:200], f"not {shape}: {npy[:200]!r}")
        # The request as JSON and as a curl command: what the page sends.
        Select(page.el("request-kind")).select_by_value("multiangle")
        request = json.loads(download("dl-json", "glint-multiangle.json"))
        ensure(request == page.multiangle_request(), f"the JSON download is not the controls' request: {request}")
        script = download("dl-curl", "glint-multiangle.sh").decode("utf-8")
        ensure(f"curl -sS -X POST '{base}/v1/multiangle'" in script, script[:300])
        ensure(json.loads(script.split("<<'JSON'\n", 1)[1].rsplit("\nJSON", 1)[0]) == request, script)
        Select(page.el("request-kind")).select_by_value("color")
        # PNG: the picture shown.
        if state["render"]:
            png = download("dl-png", "glint-render.png")
            ensure(png.startswith(b"\x89PNG\r\n\x1a\n"), repr(png[:20]))

    def an_error_is_shown_at_its_control():
        note = page.el("varnish-index-error")
        page.change(lambda: page.type_into("varnish-index", "5"))
        ensure(note.is_displayed(), "no error next to the varnish index")
        ensure("varnish.index" in note.text, f"the note does not carry the API's message: {note.text!r}")
        ensure(page.el("varnish-index").get_attribute("aria-invalid") == "true", "the box is not marked invalid")
        ensure(page.card_state("brdf") == "error", f"brdf is {page.card_state('brdf')}")
        ensure("Varnish refractive index" in page.el("brdf-status").text, page.el("brdf-status").text)
        # The view's status links to the control at fault.
        page.el("brdf-status").find_element(By.TAG_NAME, "a").click()
        ensure(driver.switch_to.active_element == page.el("varnish-index"), "the link did not focus the control")
        page.change(lambda: page.type_into("varnish-index", "1.5"))
        ensure(not note.is_displayed(), f"the error stays after the fix: {note.text!r}")
        ensure(page.card_state("brdf") == "ready", page.el("brdf-status").text)

    def separation_files():
        """The PNGs the ink checks upload, written once into the work folder."""
        if "separations" not in state:
            # Black and white quarters round the can (of which a half faces
            # the camera, so at least two show).
            quarters = png(64, 32, 0, lambda x, y: b"\x00" if (x // 16) % 2 == 0 else b"\xff")
            bands = png(64, 32, 0, lambda x, y: b"\x00" if (y // 8) % 2 == 0 else b"\xff")
            colour = png(8, 8, 2, lambda x, y: b"\x20\x80\xc0")
            paths = {}
            for name, data in [("quarters.png", quarters), ("bands.png", bands), ("colour.png", colour)]:
                paths[name] = os.path.join(work, name)
                with open(paths[name], "wb") as f:
                    f.write(data)
            state["separations"] = paths
        return state["separations"]

    def all_views():
        return ["brdf", "color", "multiangle"] + (["render"] if state["render"] else [])

    def a_separation_changes_the_picture():
        if not state["render"]:
            raise Skipped("POST /v1/render answers 404 on this server")
        files = separation_files()
        page.change(lambda: page.el("add-ink").click())
        page.views_ready(all_views())
        key = page.ink_key(0)
        ensure(driver.switch_to.active_element == page.el(f"{key}-name"), "the new ink's name is not focused")
        every_control_has_a_label()
        name = page.value(f"{key}-name")
        plain = page.picture_pixels(["inkPlain"])
        ensure(plain and plain["lit"] > 0, f"a black picture: {plain}")
        # The separation: its file input, as a user picks a file.
        page.change(lambda: page.el(f"{key}-file").send_keys(files["quarters.png"]))
        page.views_ready(all_views())
        ensure("quarters.png" in page.el(f"{key}-file-name").text, page.el(f"{key}-file-name").text)
        mapped = page.picture_pixels(["inkMapped", "inkPlain"])
        ensure(mapped["changed"] > 0, f"the separation did not change the picture: {mapped}")
        plan = json.loads(page.el("render-plan").get_attribute("textContent"))
        ensure(plan.get("coverage_combinations", 0) >= 2, f"the plan's coverage_combinations: {plan}")
        # The render request, as downloaded: the ink and its separation.
        Select(page.el("request-kind")).select_by_value("render")
        request = json.loads(download("dl-json", "glint-render.json"))
        Select(page.el("request-kind")).select_by_value("color")
        with open(files["quarters.png"], "rb") as f:
            sent = base64.b64encode(f.read()).decode()
        ensure(request.get("artwork") == {name: sent}, f"the render request's artwork: {str(request.get('artwork'))[:200]}")
        ensure([i["name"] for i in request["print"]["inks"]] == [name], f"the render request's inks: {request['print']}")
        # The other views take no artwork.
        ensure("artwork" not in driver.execute_script("return requests().multiangle"), "artwork sent to /v1/multiangle")

    def a_colour_separation_is_an_error_at_its_upload():
        if not state["render"]:
            raise Skipped("POST /v1/render answers 404 on this server")
        key = page.ink_key(0)
        note = page.el(f"{key}-file-error")
        page.change(lambda: page.el(f"{key}-file").send_keys(separation_files()["colour.png"]))
        ensure(page.card_state("render") == "error", f"render is {page.card_state('render')}")
        ensure(note.is_displayed() and "greyscale" in note.text, f"the upload's note: {note.text!r}")
        ensure("Separation" in page.el("render-status").text, page.el("render-status").text)
        page.views_ready(["brdf", "color", "multiangle"])
        page.change(lambda: page.el(f"{key}-clear").click())
        ensure(not note.is_displayed(), f"the error stays after the clear: {note.text!r}")
        page.views_ready(all_views())
        ensure("artwork" not in driver.execute_script("return requests().render"), "artwork sent after the clear")

    def coverage_changes_the_multiangle_values():
        if not driver.find_elements(By.CSS_SELECTOR, "#inks > li"):
            page.change(lambda: page.el("add-ink").click())
        key = page.ink_key(0)
        before = page.multiangle_lab()
        page.change(lambda: page.type_into(f"{key}-coverage", "1"))
        page.views_ready(all_views())
        after = page.multiangle_lab()
        ensure(after != before, f"the coverage did not change the multi-angle values: {after}")
        Select(page.el("request-kind")).select_by_value("multiangle")
        request = json.loads(download("dl-json", "glint-multiangle.json"))
        ensure(request["print"]["inks"][0]["coverage"] == 1, f"the request's inks: {request.get('print')}")
        status, answer = post(base, "/v1/multiangle", request)
        ensure(status == 200, f"/v1/multiangle answered {status}: {answer[:300]!r}")
        for shown, want in zip(after, json.loads(answer)["results"]):
            ensure(all(close_to_shown(a, b) for a, b in zip(shown, want["lab"])), f"shown {shown}, /v1/multiangle {want['lab']}")
        # A coverage out of range: the API's 422 on print.inks[0].coverage,
        # next to that ink's coverage box.
        note = page.el(f"{key}-coverage-error")
        page.change(lambda: page.type_into(f"{key}-coverage", "2"))
        ensure(note.is_displayed() and "coverage" in note.text, f"the coverage's note: {note.text!r}")
        ensure(page.card_state("multiangle") == "error", f"multiangle is {page.card_state('multiangle')}")
        page.change(lambda: page.type_into(f"{key}-coverage", "1"))
        ensure(not note.is_displayed(), f"the error stays after the fix: {note.text!r}")
        ensure(page.multiangle_lab() == after, "back at coverage 1, other values")
        # An absorbing layer under the varnish, as a constant τ.
        page.change(lambda: page.el("add-layer").click())
        page.views_ready(all_views())
        every_control_has_a_label()
        layered = page.multiangle_lab()
        ensure(layered != after, f"the layer did not change the multi-angle values: {layered}")
        layers = driver.execute_script("return requests().multiangle.varnish.layers")
        ensure(layers == [{"optical_depth": 0.3}], f"the request's layers: {layers}")
        # Removed again: the values of before.
        layer = driver.find_elements(By.CSS_SELECTOR, "#layers > li")[0].get_attribute("id")
        page.change(lambda: page.el(f"{layer}-remove").click())
        ensure(page.multiangle_lab() == after, "removing the layer did not restore the values")
        Select(page.el("request-kind")).select_by_value("color")

    def a_fit_shows_its_residuals_and_loads_the_fitted_scene():
        # A fresh page: the scene at its defaults (aluminium, varnished), the
        # viewing untouched, so that the export's own D65 and 10° are the fit's.
        driver.get(base + "/")
        page.wait_refreshed(0)
        every_control_has_a_label()
        ensure(driver.execute_script("return fitFree()") == ["m", "metal"], "the default free parameters")
        page.choose_fit_file(EXPORT)
        ensure(page.fit() == "ready", f"the fit: {page.el('fit-status').text}")
        rows = driver.find_elements(By.CSS_SELECTOR, "#fit-residuals tr")
        ensure(len(rows) == 6, f"{len(rows)} residual rows for the six angles")
        metal = page.el("fit-metal")
        ensure(metal.get_attribute("data-metal") == "au" and "(au)" in metal.text, f"the metal shown: {metal.text!r}")
        # The request the page sent is the one this script builds; the API's
        # answer to it has the ΔE00 max the page shows.
        # As it is, CRLF and all (the file input sends the bytes).
        with open(EXPORT, encoding="utf-8", newline="") as f:
            export = f.read()
        request = json.loads(download("dl-fit-json", "glint-fit.json"))
        want = page.fit_request({"cgats": export})
        ensure(request == want, f"the fit request downloaded is not the controls': {str(request)[:400]}")
        script = download("dl-fit-curl", "glint-fit.sh").decode("utf-8")
        ensure(f"curl -sS -X POST '{base}/v1/fit'" in script, script[:300])
        ensure(json.loads(script.split("<<'JSON'\n", 1)[1].rsplit("\nJSON", 1)[0]) == request, script[:300])
        status, answer = post(base, "/v1/fit", want, timeout=FIT_TIMEOUT_S)
        ensure(status == 200, f"/v1/fit answered {status}: {answer[:300]!r}")
        expected = json.loads(answer)
        shown = page.el("fit-de").text.split("max ")[1].strip()
        ensure(close_to_printed(shown, expected["de2000"]["max"]), f"ΔE00 max shown {shown}, /v1/fit {expected['de2000']['max']}")
        ensure(expected["illuminant"] == "D65" and expected["observer"] == "CIE1964_10", "not the export's viewing")
        # The chart: the line through the eight predictions (5° and 10°
        # marked beyond the instrument), the six measurements.
        count = lambda css: len(driver.find_elements(By.CSS_SELECTOR, f"#fit-chart {css}"))  # noqa: E731
        ensure(count("circle.predicted") == 8 and count("circle.predicted.beyond") == 2, "the predicted points")
        ensure(count("circle.measured") == 6, f"{count('circle.measured')} measured points")
        ensure(count("path.curve") == 1 and count("line.mark.beyond") == 2, "the predicted line and its marks")
        # The fitted scene, as the page's answer has it.
        answer = json.loads(download("dl-fit-answer", "glint-fit-answer.json"))
        fitted_m = answer["scene"]["roughness"]["m"]
        before = page.picture_pixels(["fitBefore"]) if state["render"] else None
        page.change(lambda: page.el("fit-use").click())
        page.views_ready(all_views())
        ensure(page.value("material") == "au", f"the material after the fitted scene: {page.value('material')}")
        ensure(page.value("roughness-kind") == "isotropic" and page.number("m") == fitted_m, f"m shows {page.value('m')}, fitted {fitted_m}")
        ensure((page.value("illuminant"), page.value("observer")) == ("D65", "CIE1964_10"), "not the fit's viewing")
        ensure(page.el("fit-use-note").text.startswith("Loaded:"), page.el("fit-use-note").text)
        if state["render"]:
            after = page.picture_pixels(["fitAfter", "fitBefore"])
            ensure(after["changed"] > 0, f"the fitted scene did not change the picture: {after}")
        # The swatches are the fitted surface's: the fit's own predictions.
        predicted = {r["aspecular_deg"]: r["lab"] for r in answer["predicted"]["results"]}
        for item, shown_lab in zip(driver.find_elements(By.CSS_SELECTOR, "#multiangle-swatches li"), page.multiangle_lab()):
            want_lab = predicted[float(item.get_attribute("data-aspecular"))]
            ensure(all(close_to_shown(a, b) for a, b in zip(shown_lab, want_lab)), f"swatch {shown_lab}, the fit predicted {want_lab}")

    def fit_errors_are_shown_at_their_inputs():
        # A CGATS file with no data format: the API's 422 on
        # measurements.cgats, next to the upload.
        broken = os.path.join(work, "broken.cgats")
        with open(broken, "w", encoding="utf-8") as f:
            f.write("CGATS.17\nBEGIN_DATA\nnot a measurement\nEND_DATA\n")
        note = page.el("fit-file-error")
        page.choose_fit_file(broken)
        ensure(page.fit() == "error", f"the broken file fitted: {page.el('fit-status').text}")
        ensure(note.is_displayed() and "CGATS" in note.text, f"the upload's note: {note.text!r}")
        ensure(page.el("fit-file").get_attribute("aria-invalid") == "true", "the upload is not marked invalid")
        ensure("Measurements" in page.el("fit-status").text, page.el("fit-status").text)
        page.choose_fit_file(EXPORT)
        ensure(not note.is_displayed(), f"the error stays with another file: {note.text!r}")
        # The metal and the n/κ scales together: the API's 422 on free, next
        # to the checkboxes.
        group_note = page.el("fit-free-error")
        page.el("fit-free-nk-scale").click()
        ensure(page.fit() == "error", f"metal and nk_scale fitted: {page.el('fit-status').text}")
        ensure(group_note.is_displayed() and "nk_scale" in group_note.text, f"the free parameters' note: {group_note.text!r}")
        page.el("fit-free-nk-scale").send_keys(Keys.SPACE)
        ensure(not group_note.is_displayed(), f"the error stays once unchecked: {group_note.text!r}")
        ensure(not note.is_displayed(), "an error at the upload")

    def screenshot():
        # A fresh page in a scene that shows every view: gold under the
        # varnish, the spectrum 35° off the mirror, a target for ΔE00.
        driver.get(base + "/")
        page.wait_refreshed(0)

        def act():
            Select(page.el("material")).select_by_value("au")
            page.type_into("observation", "10")
            for id_, v in [("target-l", "95"), ("target-a", "8"), ("target-b", "45")]:
                page.type_into(id_, v)

        page.change(act)
        # The export fitted (its varnish index free too: the export is of
        # bare gold), the results left beside the scene, which stays.
        page.el("fit-free-varnish-index").click()
        page.choose_fit_file(EXPORT)
        ensure(page.fit() == "ready", f"the fit: {page.el('fit-status').text}")
        # One ink: a cyan spectrum, with bands round the can as its separation.
        page.change(lambda: page.el("add-ink").click())
        key = page.ink_key(0)

        def ink():
            page.type_into(f"{key}-name", "cyan")
            Select(page.el(f"{key}-depth-form")).select_by_value("table")

        page.change(ink)
        if state["render"]:
            page.change(lambda: page.el(f"{key}-file").send_keys(separation_files()["bands.png"]))
        # Tall enough for the whole page: the cards, and the controls (a
        # column that scrolls on its own in a shorter window), emulated as
        # the viewport itself so that the page's 100vh is that height. The
        # controls' own height depends on the viewport's: a generous one
        # first, then the page's height in it.
        def viewport(height):
            driver.execute_cdp_cmd(
                "Emulation.setDeviceMetricsOverride",
                {"width": 1440, "height": height, "deviceScaleFactor": 1, "mobile": False},
            )

        viewport(4000)
        viewport(driver.execute_script("return Math.ceil(document.querySelector('.layout').getBoundingClientRect().bottom)"))
        # From the top, with no focus ring on the last box typed into.
        driver.execute_script("document.activeElement.blur(); window.scrollTo(0, 0)")
        time.sleep(0.3)
        os.makedirs(os.path.dirname(args.screenshot) or ".", exist_ok=True)
        ensure(driver.save_screenshot(args.screenshot), "no screenshot")
        print(f"     screenshot: {args.screenshot}")

    started = time.monotonic()
    try:
        check("the page loads and refreshes with no error in the browser's log", loads_without_console_errors)
        check("every control has a label", every_control_has_a_label)
        check("a roughness typed from the keyboard changes the curve", roughness_changes_the_curve)
        check("... and the picture's pixels", roughness_changes_the_picture)
        check("every option of every select refreshes the views without an error", every_option_refreshes_without_an_error)
        check("the multi-angle values shown equal /v1/multiangle's", multiangle_values_equal_the_api)
        check("the downloads (CGATS, .npy, JSON, curl, PNG) arrive and agree with the page", downloads_arrive)
        # The browser logs the 422 answers as failed requests (the page itself
        # logs nothing).
        check("an API error is shown next to its control", an_error_is_shown_at_its_control, expected_statuses=[422])
        check("an ink's uploaded separation changes the picture and is sent as artwork", a_separation_changes_the_picture)
        check(
            "a separation in colour is an error next to its upload, gone once cleared",
            a_colour_separation_is_an_error_at_its_upload,
            expected_statuses=[422],
        )
        check(
            "an ink's coverage and an absorbing layer change the multi-angle values",
            coverage_changes_the_multiangle_values,
            expected_statuses=[422],
        )
        check("an instrument's export fitted: residuals, ΔE00 as /v1/fit's, the fitted scene loaded", a_fit_shows_its_residuals_and_loads_the_fitted_scene)
        check(
            "a broken file and a refused choice of parameters are errors next to their inputs",
            fit_errors_are_shown_at_their_inputs,
            expected_statuses=[422],
        )
        check("screenshot", screenshot)
    finally:
        driver.quit()
        shutil.rmtree(work, ignore_errors=True)
    print(f"browser: {time.monotonic() - started:.0f} s in the browser")
    print(f"browser: {results['passed']} passed, {results['failed']} failed, {results['skipped']} skipped")
    sys.exit(1 if results["failed"] else 0)


if __name__ == "__main__":
    main()
