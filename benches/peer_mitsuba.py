#!/usr/bin/env python3
"""The peer comparison of BENCHMARKS.md: Mitsuba 3's `roughconductor` BSDF
(Beckmann, complex index, LLVM-vectorised CPU variant) against `glint bench`
on the same scene: bare metal n = 0.2, k = 3.0, alpha_u = 0.2, alpha_v = 0.3
(Mitsuba's Beckmann alpha is the r.m.s. slope m of docs/model.md), light and view
uniform over the hemisphere.

Mitsuba is installed only for this comparison, never as a dependency of the
service:

    apt-get install libllvm19      # Mitsuba's LLVM back end (LLVM 15 aborts)
    pip install mitsuba==3.9.1     # in a venv
    python3 benches/peer_mitsuba.py [--threads 1] [--samples 4194304] [--rounds 1]

It times Mitsuba's BSDF in two variants, single precision, from f32
directions in its local frame (wi, wo):

* `llvm_ad_mono`: one wavelength an evaluation, against Glint's 1-wavelength
  figures (`brdf_exact_1lambda`, `brdf_fast_1lambda`);
* `llvm_ad_spectral`: four wavelengths an evaluation, so its rate is counted
  per (geometry, wavelength) sample, four to an evaluation, against Glint's
  81-wavelength figures (`brdf_exact_81lambda`, `brdf_fast_81lambda`: samples
  per (geometry, wavelength), from the f64 pairs, into f64 spectra).

Then `glint bench --json` (its four BRDF measurements, `--only`) at the same
thread count, in the same run, and the ratios. Glint's fast 1-wavelength
figure is from f32 pairs in the stroke frame (h, cos psi, cos theta), and
again from the f64 pairs its exact path starts from.
"""

import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import time


def find_llvm():
    for pattern in ("/usr/lib/llvm-19/lib/libLLVM*.so*", "/usr/lib/x86_64-linux-gnu/libLLVM-19*.so*",
                    "/usr/lib/x86_64-linux-gnu/libLLVM.so.19*"):
        hits = sorted(glob.glob(pattern))
        if hits:
            return hits[0]
    return None


def mitsuba_rate(variant, threads, samples, repeats=5):
    llvm = find_llvm()
    if llvm:
        os.environ.setdefault("DRJIT_LIBLLVM_PATH", llvm)
    import drjit as dr
    import mitsuba as mi

    mi.set_variant(variant)
    dr.set_thread_count(threads)
    bsdf = mi.load_dict({
        "type": "roughconductor",
        "distribution": "beckmann",
        "alpha_u": 0.2,
        "alpha_v": 0.3,
        "eta": 0.2,
        "k": 3.0,
        "sample_visible": False,
    })
    rng = mi.PCG32(size=samples)

    def hemisphere():
        u, v = rng.next_float32(), rng.next_float32()
        return mi.warp.square_to_uniform_hemisphere(mi.Point2f(u, v))

    si = dr.zeros(mi.SurfaceInteraction3f, samples)
    si.wi = hemisphere()
    si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
    wo = hemisphere()
    ctx = mi.BSDFContext()
    dr.eval(si.wi, wo)
    value = bsdf.eval(ctx, si, wo)  # compile the kernel once
    dr.eval(value)
    dr.sync_thread()
    best = float("inf")
    for _ in range(repeats):
        dr.kernel_history_clear() if hasattr(dr, "kernel_history_clear") else None
        start = time.perf_counter()
        value = bsdf.eval(ctx, si, wo)
        dr.eval(value)
        dr.sync_thread()
        best = min(best, time.perf_counter() - start)
    return samples / best


def glint_rates(threads):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=root, check=True)
    out = subprocess.run(
        [os.path.join(root, "target/release/glint"), "bench", "--json", "--threads", str(threads),
         "--only", "brdf_exact_1lambda,brdf_fast_1lambda,brdf_exact_81lambda,brdf_fast_81lambda"],
        cwd=root, check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)["results"]


def one_round(args):
    """Both sides once, the peer first; prints the figures and returns the ratios."""
    peer = {}
    for variant in ("llvm_ad_mono", "llvm_ad_spectral"):
        try:
            peer[variant] = mitsuba_rate(variant, args.threads, args.samples)
        except Exception as error:  # noqa: BLE001 - report and carry on with Glint's side
            print(f"mitsuba {variant} unavailable: {error}", file=sys.stderr)
    mono = peer.get("llvm_ad_mono")
    # Four wavelengths an evaluation: per (geometry, wavelength) sample.
    spectral_peer = 4 * peer["llvm_ad_spectral"] if "llvm_ad_spectral" in peer else None
    glint = glint_rates(args.threads)
    one = glint["brdf_exact_1lambda"]["samples_per_s"]
    spectral = glint["brdf_exact_81lambda"]["samples_per_s"]
    fast = glint["brdf_fast_1lambda"]["samples_per_s"]
    fast_f64 = glint["brdf_fast_1lambda"]["samples_per_s_from_f64_pairs"]
    fast_error = glint["brdf_fast_1lambda"]["max_rel_error"]
    fast_spectral = glint["brdf_fast_81lambda"]["samples_per_s"]
    fast_spectral_error = glint["brdf_fast_81lambda"]["max_rel_error"]

    def against(value, reference):
        return f"  ({value / reference:.2f}x the peer)" if reference else ""

    print(f"threads: {args.threads}")
    if mono:
        print(f"mitsuba roughconductor (llvm_ad_mono, f32): {mono:.3e} evaluations/s")
    print(f"glint exact, 1 wavelength (f64):         {one:.3e} samples/s" + against(one, mono))
    print(f"glint fast, 1 wavelength (f32, max error {fast_error:.1e}), from f32 pairs: {fast:.3e} samples/s" + against(fast, mono))
    print(f"glint fast, 1 wavelength, from the f64 pairs exact starts from: {fast_f64:.3e} samples/s" + against(fast_f64, mono))
    if spectral_peer:
        print(f"mitsuba roughconductor (llvm_ad_spectral, f32, 4 wavelengths an evaluation): "
              f"{peer['llvm_ad_spectral']:.3e} evaluations/s = {spectral_peer:.3e} wavelength samples/s")
    print(f"glint exact, 81 wavelengths (f64):       {spectral:.3e} samples/s" + against(spectral, spectral_peer))
    print(f"glint fast, 81 wavelengths (f32 lanes, f64 out, max error {fast_spectral_error:.1e}): "
          f"{fast_spectral:.3e} samples/s" + against(fast_spectral, spectral_peer))
    if spectral_peer:
        print(f"81-wavelength spectrum: glint exact {81e9 / spectral:.0f} ns, fast {81e9 / fast_spectral:.0f} ns; "
              f"the peer's 81 wavelengths {81e9 / spectral_peer:.0f} ns")
    ratios = {}
    if mono:
        ratios.update({"exact 1 λ": one / mono, "fast 1 λ from f32 pairs": fast / mono,
                       "fast 1 λ from f64 pairs": fast_f64 / mono})
    if spectral_peer:
        ratios.update({"exact 81 λ": spectral / spectral_peer, "fast 81 λ": fast_spectral / spectral_peer})
    return ratios


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--samples", type=int, default=1 << 22)
    parser.add_argument("--rounds", type=int, default=1,
                        help="rounds of both sides, one after the other; with more than one, "
                             "each ratio's median and range over them (on a noisy host one "
                             "round's ratio says little)")
    args = parser.parse_args()
    rounds = []
    for k in range(args.rounds):
        if args.rounds > 1:
            print(f"round {k + 1} of {args.rounds}")
        rounds.append(one_round(args))
    if args.rounds > 1:
        print(f"over {args.rounds} rounds, glint / peer: median (least–greatest)")
        for name in rounds[0]:
            values = [r[name] for r in rounds if name in r]
            print(f"  {name}: {statistics.median(values):.2f}x ({min(values):.2f}–{max(values):.2f})")


if __name__ == "__main__":
    main()
