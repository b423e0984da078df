#!/usr/bin/env python3
"""Checks Glint's CxF3 answers against the schema and against its JSON.

Usage: cxf.py BASE_URL OUT_DIR XSD

For each case below it POSTs a colour request as CxF (``?format=cxf`` or
``Accept: application/xml``) and the same request as JSON with every
wavelength evaluated (``include_spectrum``; for /v1/multiangle, /v1/color at
its six geometries, which is what the CxF answer evaluates), then checks:

* the document validates against the CxF3 core schema (``xmllint --schema``);
* colour-cxf reads it, and its XYZ, CIELAB and reflectance spectra equal the
  JSON answer's numbers exactly (both print the shortest decimal of the same
  f64), its ColorSpecification references resolve, the BRDFAngle of each
  Object gives back the JSON geometry, the white point is ``white_xyz``;
* spectra beyond the schema's range (radiance factors of 3 and more near the
  mirror) are absent from ColorValues and present in Glint's CustomResources
  block with the JSON values;
* the flop index tag of a multi-angle document agrees with the L* it holds.

Prints one line per failed check and ends with ``cxf: N passed, M failed``;
exits 1 if any check failed.
"""

import json
import math
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import colour_cxf
from colour_cxf import cxf3

GLINT_NS = "urn:glint:cxf:1"
GAMMAS = [-15.0, 15.0, 25.0, 45.0, 75.0, 110.0]

passed = 0
failed = 0


def check(condition, what):
    """Counts one check; prints it when it fails."""
    global passed, failed
    if condition:
        passed += 1
    else:
        failed += 1
        print(f"cxf: FAILED {what}")


def post(base, path, body, accept=None):
    """POSTs JSON ``body``: (status, content type, bytes)."""
    req = urllib.request.Request(
        base + path, data=json.dumps(body).encode(), method="POST"
    )
    req.add_header("content-type", "application/json")
    if accept:
        req.add_header("accept", accept)
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            return r.status, r.headers.get("content-type", ""), r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers.get("content-type", ""), e.read()


def wait_ready(base):
    for _ in range(300):
        try:
            with urllib.request.urlopen(base + "/readyz", timeout=5) as r:
                if r.status == 200:
                    return
        except (urllib.error.URLError, OSError):
            pass
        time.sleep(0.1)
    sys.exit("cxf: the server is not ready after 30 s")


def geometry_of_brdf_angle(incidence, aspecular, azimuth):
    """(θ, φ) of a BRDFAngle, Glint's convention (docs/cxf.md), written
    again here from the documentation."""
    signed = incidence - aspecular
    phi = (azimuth or 0.0) + (0.0 if signed >= 0 else 180.0)
    phi = phi % 360.0
    if phi > 180.0:
        phi -= 360.0
    return abs(signed), phi


def glint_spectra(doc):
    """Glint's out-of-range spectra, by Object Id, from CustomResources."""
    out = {}
    custom = doc.custom_resources
    if custom is None:
        return out
    for block in custom.other_element:
        if getattr(block, "qname", "") != f"{{{GLINT_NS}}}OutOfRangeValues":
            continue
        for obj in block.children:
            if getattr(obj, "qname", "") != f"{{{GLINT_NS}}}Object":
                continue
            for child in obj.children:
                if getattr(child, "qname", "") == f"{{{GLINT_NS}}}ReflectanceSpectrum":
                    out[obj.attributes["Id"]] = (
                        int(child.attributes["StartWL"]),
                        int(child.attributes["Increment"]),
                        [float(t) for t in child.text.split()],
                    )
    return out


def compare(name, xml_bytes, answer, multiangle=False, expect_out_of_range=False):
    """The checks of one document against its JSON ``answer``."""
    doc = colour_cxf.read_cxf(xml_bytes)
    objects = doc.resources.object_collection.object_value
    specs = {
        s.id: s for s in doc.resources.color_specification_collection.color_specification
    }
    results = answer["results"]
    check(len(objects) == len(results), f"{name}: {len(objects)} objects")
    extra = glint_spectra(doc)
    grid = answer["wavelengths_nm"]
    lows = []
    for i, (obj, r) in enumerate(zip(objects, results)):
        where = f"{name} object {i + 1}"
        values = obj.color_values.choice
        spectra = [v for v in values if isinstance(v, cxf3.ReflectanceSpectrum)]
        labs = [v for v in values if isinstance(v, cxf3.ColorCielab)]
        xyzs = [v for v in values if isinstance(v, cxf3.ColorCiexyz)]
        check(len(labs) == 1 and len(xyzs) == 1, f"{where}: one Lab and one XYZ")
        lab, xyz = labs[0], xyzs[0]
        check([lab.l, lab.a, lab.b] == r["lab"], f"{where}: Lab {lab} != {r['lab']}")
        check([xyz.x, xyz.y, xyz.z] == r["xyz"], f"{where}: XYZ {xyz} != {r['xyz']}")
        beta = r["radiance_factor"]
        in_range = all(-0.1 < b < 3.0 for b in beta)
        if in_range:
            check(len(spectra) == 1, f"{where}: one ReflectanceSpectrum")
            s = spectra[0]
            check(s.value == beta, f"{where}: spectrum differs from radiance_factor")
            check(s.start_wl == grid[0], f"{where}: StartWL {s.start_wl}")
        else:
            lows.append(i)
            check(not spectra, f"{where}: an out-of-range ReflectanceSpectrum")
            check(obj.id in extra, f"{where}: no spectrum in CustomResources")
            if obj.id in extra:
                start, inc, vals = extra[obj.id]
                check(vals == beta, f"{where}: CustomResources spectrum differs")
                check((start, inc) == (grid[0], grid[1] - grid[0]), f"{where}: custom grid")
            check(obj.comment and "CustomResources" in obj.comment, f"{where}: Comment")
        refs = {v.color_specification for v in values}
        check(len(refs) == 1 and refs <= specs.keys(), f"{where}: references {refs}")
        spec = specs[next(iter(refs))]
        wr = spec.measurement_spec.wavelength_range
        check(
            (wr.start_wl, wr.increment) == (grid[0], grid[1] - grid[0]),
            f"{where}: WavelengthRange",
        )
        angles = spec.measurement_spec.geometry_choice.choice.brdfangle
        check(len(angles) == 1, f"{where}: one BRDFAngle")
        a = angles[0]
        theta, phi = geometry_of_brdf_angle(a.illumination_angle, a.aspecular, a.azimuth)
        check(
            a.illumination_angle == r["incidence_deg"]
            and math.isclose(theta, r["observation_deg"], abs_tol=1e-9)
            and math.isclose(phi, r["azimuth_deg"], abs_tol=1e-9),
            f"{where}: BRDFAngle {a} is not the geometry of {r}",
        )
        if multiangle:
            check(a.aspecular == GAMMAS[i] and a.notation == f"45as{GAMMAS[i]:g}", f"{where}: {a}")
        illuminant = spec.tristimulus_spec.illuminant_or_custom_illuminant
        if answer["illuminant"] == "custom":
            check(isinstance(illuminant, cxf3.CustomIlluminant), f"{where}: CustomIlluminant")
        else:
            check(illuminant.value.value == answer["illuminant"], f"{where}: illuminant")
            check(
                [illuminant.x, illuminant.y, illuminant.z] == answer["white_xyz"],
                f"{where}: white point",
            )
        observer = {"CIE1931_2": "2_Degree", "CIE1964_10": "10_Degree"}[answer["observer"]]
        check(spec.tristimulus_spec.observer.value.value == observer, f"{where}: observer")
        method = {"integrate": "E308_1nm", "astm-e308": "E308_Table5"}[answer["method"]]
        check(spec.tristimulus_spec.method.value.value == method, f"{where}: method")
    check(bool(lows) == expect_out_of_range, f"{name}: out-of-range objects {lows}")
    if multiangle:
        tags = {t.name: t.value for t in doc.file_information.tag}
        l = {g: obj_lab(o) for g, o in zip(GAMMAS, objects)}
        if l[15.0] >= l[110.0] and l[45.0] > 0:
            fi = 2.69 * (l[15.0] - l[110.0]) ** 1.11 / l[45.0] ** 0.86
            check(math.isclose(float(tags["FlopIndex"]), fi, rel_tol=1e-12), f"{name}: FlopIndex")
        else:
            check(tags["FlopIndex"] == "undefined", f"{name}: FlopIndex undefined")


def obj_lab(obj):
    return next(v.l for v in obj.color_values.choice if isinstance(v, cxf3.ColorCielab))


def scene(**more):
    base = {
        "material": {"metal": "au"},
        "roughness": {"m_parallel": 0.15, "m_perpendicular": 0.3, "stroke_azimuth_deg": 20},
        "varnish": {"index": 1.5},
    }
    base.update(more)
    return base


def multiangle_geometry():
    return [
        {
            "incidence_deg": 45,
            "observation_deg": abs(45 - g),
            "azimuth_deg": 0 if 45 - g >= 0 else 180,
        }
        for g in GAMMAS
    ]


def main():
    base, out, xsd = sys.argv[1], Path(sys.argv[2]), sys.argv[3]
    wait_ready(base)
    geometry = [
        {"incidence_deg": 45, "observation_deg": 30},
        {"incidence_deg": 45, "observation_deg": 65, "azimuth_deg": 180},
        {"incidence_deg": 30, "observation_deg": 20, "azimuth_deg": 90},
    ]
    wl10 = {"start": 380, "stop": 780, "step": 10}
    spd_wl = list(range(380, 781, 5))
    spd = [1.0 + (l - 380) / 200.0 for l in spd_wl]
    # name, route, CxF request, JSON request (all wavelengths), accept,
    # whether an Object is beyond the schema's reflectance range.
    cases = [
        ("color-gold", "/v1/color", scene(geometry=geometry, wavelengths_nm=wl10), None, None, False),
        (
            "color-silver-mirror",
            "/v1/color",
            {
                "material": {"metal": "ag"},
                "roughness": {"m": 0.05},
                "geometry": [
                    {"incidence_deg": 45, "observation_deg": 45},
                    {"incidence_deg": 45, "observation_deg": 0},
                ],
                "wavelengths_nm": {"start": 400, "stop": 700, "step": 5},
            },
            None,
            "application/xml",
            True,
        ),
        (
            "color-custom-spd-e308",
            "/v1/color",
            scene(
                geometry=geometry,
                illuminant={"wavelengths_nm": spd_wl, "values": spd},
                observer="CIE1964_10",
                method="astm-e308",
                wavelengths_nm={"start": 380, "stop": 780, "step": 20},
            ),
            None,
            None,
            False,
        ),
        (
            "color-default-grid",
            "/v1/color",
            scene(geometry=geometry),
            scene(geometry=geometry, wavelengths_nm={"start": 380, "stop": 780, "step": 2}),
            None,
            False,
        ),
        (
            "multiangle-d65",
            "/v1/multiangle",
            scene(illuminant="D65", wavelengths_nm=wl10),
            scene(illuminant="D65", wavelengths_nm=wl10, geometry=multiangle_geometry()),
            None,
            False,
        ),
        # β > 3 at 45as-15 and 45as15 under the varnish.
        (
            "multiangle-smooth-aluminium",
            "/v1/multiangle",
            {"material": {"metal": "al"}, "roughness": {"m": 0.08}, "varnish": {"index": 1.5}},
            {
                "material": {"metal": "al"},
                "roughness": {"m": 0.08},
                "varnish": {"index": 1.5},
                "geometry": multiangle_geometry(),
                "wavelengths_nm": {"start": 380, "stop": 780, "step": 2},
            },
            None,
            True,
        ),
    ]
    for name, route, request, json_request, accept, out_of_range in cases:
        path = route if accept else route + "?format=cxf"
        status, ctype, body = post(base, path, request, accept)
        check(status == 200, f"{name}: status {status}: {body[:300]!r}")
        if status != 200:
            continue
        check(ctype == "application/xml; charset=utf-8", f"{name}: content type {ctype}")
        file = out / f"{name}.xml"
        file.write_bytes(body)
        valid = subprocess.run(
            ["xmllint", "--noout", "--schema", xsd, str(file)],
            capture_output=True,
            text=True,
        )
        check(valid.returncode == 0, f"{name}: xmllint: {valid.stderr.strip()}")
        json_request = dict(json_request or request)
        json_request["include_spectrum"] = True
        status, _, answer = post(base, "/v1/color", json_request)
        check(status == 200, f"{name}: JSON status {status}")
        if status != 200:
            continue
        compare(
            name,
            body,
            json.loads(answer),
            multiangle=route == "/v1/multiangle",
            expect_out_of_range=out_of_range,
        )
    # A grid CxF3 cannot hold: 422 on wavelengths_nm, never resampled.
    status, _, body = post(
        base, "/v1/color?format=cxf", scene(geometry=geometry, wavelengths_nm={"start": 380, "stop": 780, "step": 4})
    )
    error = json.loads(body).get("error", {})
    check(status == 422 and error.get("field") == "wavelengths_nm", f"4 nm grid: {status} {body!r}")
    print(f"cxf: {len(cases)} documents in {out}, validated against {xsd}")
    print(f"cxf: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
