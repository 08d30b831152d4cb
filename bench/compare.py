#!/usr/bin/python3
"""Compare VOL2 with the VTK peer (vtkFixedPointVolumeRayCastMapper) in the same run.

Needs: Debian's /usr/bin/python3 with python3-vtk9, python3-numpy and python3-matplotlib, plus
xvfb and xauth (the peer re-runs itself under xvfb-run when DISPLAY is unset), and a built
VOL2 (build/vol2, see scripts/build.sh).  As root:
    apt-get install -y python3-vtk9 python3-numpy python3-matplotlib xvfb xauth

For each case (volume, mode) both renderers get
  * the same camera: VOL2 writes its default view (`vol2 render --write-view cam.json`:
    30 degree perspective from -y, z up, bounding box filling 0.8 of the height) and both
    benchmarks then read it (`--view cam.json`);
  * the same transfer function: VOL2's `--tf default` preset is the peer's default ramp
    (opacity 0 at 20% of the range to 1 at 100%, grey to white); MIP uses
    '0%:0,0,0,1;100%:1,1,1,1' in both; iso uses the same value (50% of VOL2's range) in both,
    white; the peer's fixed mapper has no iso blend, so its iso is emulated (composite with
    an opacity step at the value, shaded);
  * a sample step of 1 voxel (smallest spacing), 512x512 pixels, the same number of threads;
  * the same orbit: 5 degrees per frame about the view-up.  VOL2's bench renders untimed
    frames along the orbit for half a second (a fresh process here renders its first half
    second up to twice as slow), then `--frames 9` timed ones, and reports how many were
    untimed (K); the peer then renders K + 9 frames of the same orbit and its median is over
    the last nine: the same nine views, each renderer after K frames of its own.

Mode mapping: dvr = composite, dvr-shaded = composite-shaded, mip = mip, iso = iso (emulated
on the peer).  Timings are interleaved (VOL2 then VTK per case) and the whole set of cases
is repeated --rounds times; the table shows medians over rounds.

Image quality (first frame, azimuth 0, the same view): each renderer's PSNR against its own
reference rendered with a step of 1/8 voxel, and the PSNR between the VOL2 and VTK images at
step 1 (and at step 1/8), which only shows that both render the same thing.  Side-by-side
images (VOL2 | VTK | 4x |difference|) are written to WORK/sbs_<case>_<mode>.png.

Output: a Markdown table on stdout and one JSON object per case in --jsonl.
"""
import argparse
import datetime
import json
import os
import re
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(REPO, "..", "shared"))
PEER = os.path.join(SHARED, "peers", "vtk_render.py")
GEN = os.path.join(SHARED, "peers", "gen_synthetic.py")
BOUND = 0.4e9  # one core, trilinear sample = eight voxel reads: about 0.4 G samples/s

MODES = {  # vol2 mode -> peer mode
    "dvr": "composite",
    "dvr-shaded": "composite-shaded",
    "mip": "mip",
    "iso": "iso",
}
MIP_TF = "0%:0,0,0,1;100%:1,1,1,1"


def cases(work):
    """name -> (vol2 input args, peer input args, description)."""
    raw = lambda f: ([f, "--raw-dims", "256,256,256", "--raw-type", "uint8"],
                     ["--raw", f, "--dims", "256", "256", "256", "--type", "uint8"])
    raw512 = lambda f: ([f, "--raw-dims", "512,512,512", "--raw-type", "uint8"],
                        ["--raw", f, "--dims", "512", "512", "512", "--type", "uint8"])
    ml, blobs = os.path.join(work, "ml256.raw"), os.path.join(work, "blobs256.raw")
    iron = os.path.join(SHARED, "data", "scivis_ironprot", "ironProt.vtk")
    lidc = os.path.join(SHARED, "data", "ct_chest_lidc2", "LIDC2.nrrd")
    return {
        "ml256": raw(ml) + ("Marschner-Lobb 256^3 uint8 (dense)",),
        "blobs256": raw(blobs) + ("24 Gaussian blobs 256^3 uint8 (sparse)",),
        "ml512": raw512(os.path.join(work, "ml512.raw")) + ("Marschner-Lobb 512^3 uint8 (dense)",),
        "blobs512": raw512(os.path.join(work, "blobs512.raw")) + ("24 Gaussian blobs 512^3 uint8 (sparse)",),
        "ironProt": ([iron], [iron], "ironProt.vtk 68^3 uint8"),
        "LIDC2": ([lidc], [lidc], "LIDC2.nrrd CT chest"),
    }


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def run(cmd, timeout):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return 124, "", "timed out after %ds" % timeout, time.perf_counter() - t0
    except OSError as e:
        return 126, "", "cannot run %s: %s" % (cmd[0], e), time.perf_counter() - t0
    return p.returncode, p.stdout, p.stderr, time.perf_counter() - t0


def last_lines(s, n=3):
    return " | ".join(l.strip() for l in s.strip().splitlines()[-n:])


def ensure_synthetic(work, names=("ml256", "blobs256")):
    """Generate the synthetic volumes named kind+N (ml256, blobs512, ml64, ...) that are missing."""
    os.makedirs(work, exist_ok=True)
    for name in names:
        m = re.match(r"^(ml|blobs)(\d+)$", name)
        if not m:
            continue
        n = int(m.group(2))
        f = os.path.join(work, name + ".raw")
        if not (os.path.exists(f) and os.path.getsize(f) == n ** 3):
            log("generating", f)
            subprocess.run(["/usr/bin/python3", GEN, m.group(1), str(n), f], check=True,
                           stdout=sys.stderr)  # stdout is the tables


def read_png(path):
    import matplotlib.image as mpimg
    import numpy as np
    a = mpimg.imread(path)
    if a.dtype != np.float32 and a.dtype != np.float64:
        a = a.astype(np.float64) / 255.0
    if a.ndim == 2:
        a = np.stack([a] * 3, axis=-1)
    return a[..., :3].astype(np.float64)


def psnr(a, b, mask=None):
    import numpy as np
    if a is None or b is None or a.shape != b.shape:
        return None
    d = (a - b) ** 2
    if mask is not None:
        if not mask.any():
            return None
        d = d[mask]
    mse = float(d.mean())
    return float("inf") if mse == 0 else 10 * np.log10(1.0 / mse)


def interior_mask(a, b, erode=3):
    import numpy as np
    m = (a.max(axis=2) > 0.02) | (b.max(axis=2) > 0.02)
    for _ in range(erode):
        m = m & np.roll(m, 1, 0) & np.roll(m, -1, 0) & np.roll(m, 1, 1) & np.roll(m, -1, 1)
    return m


def side_by_side(a, b, path):
    import matplotlib.image as mpimg
    import numpy as np
    if a is None or b is None or a.shape != b.shape:
        return None
    gap = np.ones((a.shape[0], 4, 3)) * 0.3
    d = np.clip(np.abs(a - b) * 4, 0, 1)
    mpimg.imsave(path, np.clip(np.concatenate([a, gap, b, gap, d], axis=1), 0, 1))
    return path


def image_stats(a):
    """Fraction of lit pixels and their bounding box (rows, cols), to spot blank/framing issues."""
    import numpy as np
    if a is None:
        return None
    m = a.max(axis=2) > 0.02
    if not m.any():
        return {"lit": 0.0, "bbox": None}
    ys, xs = np.nonzero(m)
    return {"lit": float(m.mean()), "bbox": [int(ys.min()), int(ys.max()), int(xs.min()), int(xs.max())],
            "mean": float(a.mean())}


def snapshot(vol2, dest):
    """Copy the binary and its libvol2.so.* to dest; LD_LIBRARY_PATH beats its RUNPATH."""
    import glob
    import shutil
    os.makedirs(dest, exist_ok=True)
    src = os.path.dirname(os.path.abspath(vol2))
    for f in [vol2] + glob.glob(os.path.join(src, "libvol2.so*")):
        shutil.copy2(os.path.realpath(f), os.path.join(dest, os.path.basename(f)))
    os.environ["LD_LIBRARY_PATH"] = dest + (":" + os.environ["LD_LIBRARY_PATH"]
                                            if os.environ.get("LD_LIBRARY_PATH") else "")
    return os.path.join(dest, os.path.basename(vol2))


NRRD_TYPES = {"uchar": "uint8", "unsigned char": "uint8", "uint8": "uint8", "uint8_t": "uint8",
              "short": "int16", "int16": "int16", "signed short": "int16", "int16_t": "int16",
              "ushort": "uint16", "unsigned short": "uint16", "uint16": "uint16", "uint16_t": "uint16",
              "float": "float32"}


def nrrd_to_raw(path, work):
    """Peer input args for the same voxels as a headerless raw file, or a reason why not."""
    import gzip
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"\n\n")
    if not data.startswith(b"NRRD") or end < 0:
        return "not an attached-data NRRD file"
    hdr = {}
    for line in data[:end].decode("latin-1").splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        k, v = line.split(":", 1)
        hdr[k.strip().lower()] = v.strip().lstrip("=").strip()
    t = NRRD_TYPES.get(hdr.get("type", ""))
    if not t or hdr.get("dimension") != "3":
        return "type %r / dimension %r not handled" % (hdr.get("type"), hdr.get("dimension"))
    dims = hdr["sizes"].split()
    if "space directions" in hdr:
        vecs = [[float(x) for x in v.split(",")] for v in re.findall(r"\(([^)]*)\)", hdr["space directions"])]
        if len(vecs) != 3 or any(abs(vecs[i][j]) > 1e-9 for i in range(3) for j in range(3) if i != j):
            return "non-axis-aligned space directions"
        spacing = [vecs[i][i] for i in range(3)]
    else:
        spacing = [float(x) for x in hdr.get("spacings", "1 1 1").split()]
    org = [float(x) for x in re.findall(r"[-0-9.eE+]+", hdr.get("space origin", "0 0 0"))]
    if any(abs(o) > 1e-9 for o in org) or any(sp <= 0 for sp in spacing):
        return "origin %s / spacing %s: the peer's raw reader would place it elsewhere" % (org, spacing)
    enc = hdr.get("encoding", "raw")
    body = data[end + 2:]
    if enc in ("gzip", "gz"):
        body = gzip.decompress(body)
    elif enc != "raw":
        return "encoding %s not handled" % enc
    out = os.path.join(work, os.path.splitext(os.path.basename(path))[0] + ".raw")
    with open(out, "wb") as f:
        f.write(body)
    args = ["--raw", out, "--dims"] + dims + ["--type", t, "--spacing"] + ["%.10g" % x for x in spacing]
    if hdr.get("endian") == "big":
        args.append("--big-endian")
    return args


def ambient_peer(work):
    """A copy of the peer whose headlight has ambient colour 1 (VTK's default light has 0, so
    the FixedPoint mapper drops the material's ambient term); for an image check only."""
    with open(PEER) as f:
        s = f.read()
    anchor = "    ren.AddVolume(volume)\n"
    if anchor not in s:
        return None
    s = s.replace(anchor, anchor + "    _l = vtk.vtkLight()\n    _l.SetLightTypeToHeadlight()\n"
                  "    _l.SetAmbientColor(1, 1, 1)\n    ren.AutomaticLightCreationOff()\n"
                  "    ren.AddLight(_l)\n", 1)
    out = os.path.join(work, "vtk_render_ambient1.py")
    with open(out, "w") as f:
        f.write(s)
    return out


class Case:
    def __init__(self, name, mode, vin, pin, desc, args):
        self.name, self.mode, self.vin, self.pin, self.desc, self.a = name, mode, vin, pin, desc, args
        self.tag = "%s_%s" % (name, mode)
        self.cam = os.path.join(args.work, "cam_%s.json" % self.tag)
        self.rec = {"case": name, "desc": desc, "mode": mode, "peer_mode": MODES[mode],
                    "size": [args.size, args.size], "threads": args.threads, "rounds": [],
                    "errors": []}
        self.iso_value = None

    def vol2_common(self, step):
        a = self.a
        c = self.vin + ["--mode", self.mode, "--step", str(step), "--size", "%dx%d" % (a.size, a.size),
                        "--threads", str(a.threads)]
        if self.mode == "mip":
            c += ["--tf", MIP_TF]
        elif self.mode == "iso":
            c += ["--iso", "%.10g:white" % self.iso_value]
        else:
            c += ["--tf", "default"]
        return c

    def peer_common(self, step, frames):
        a = self.a
        c = ["/usr/bin/python3", PEER] + self.pin + [
            "--mapper", "fixed", "--mode", MODES[self.mode], "--sample-distance", str(step),
            "--threads", str(a.threads), "--size", str(a.size), str(a.size), "--frames", str(frames),
            "--step", str(a.orbit_step), "--view", self.cam]
        if self.mode == "mip":
            c += ["--tf", MIP_TF]
        # iso: no --iso here; the peer's --iso option fails in VTK 9.1's script (argparse gives a
        # float, parse_value calls .strip() on it), and its default, 50% of its range, is the
        # value VOL2 gets when the ranges agree (checked in prepare)
        return c

    def prepare(self):
        """Scalar range, camera, and the four quality images."""
        a, r = self.a, self.rec
        rc, out, err, _ = run([a.vol2, "info", "--json"] + self.vin, 300)
        if rc != 0:
            r["errors"].append("vol2 info failed: " + last_lines(err))
            return False
        info = json.loads(out)
        r["dims"] = info["dims"]
        r["spacing"] = info["spacing"]
        r["vol2_range"] = info["range"]
        lo, hi = info["range"]
        self.iso_value = lo + 0.5 * (hi - lo)
        if self.mode == "iso":
            r["iso_value"] = self.iso_value
        w = a.work
        img = {k: os.path.join(w, "%s_%s.png" % (self.tag, k))
               for k in ("vol2", "vol2_ref", "vtk", "vtk_ref", "vtk_ambient")}
        for f in img.values():
            if os.path.exists(f):
                os.remove(f)
        # VOL2 step 1 writes the camera everyone uses
        rc, out, err, _ = run([a.vol2, "render"] + self.vol2_common(1) + ["-o", img["vol2"],
                              "--write-view", self.cam], 600)
        if rc != 0:
            r["errors"].append("vol2 render failed: " + last_lines(err))
            return False
        # the peer's step-1 image; if it cannot read a NRRD file, give it the same voxels as raw
        rc, out, err = self.peer_image(1, img["vtk"])
        if rc != 0 and self.vin[0].lower().endswith((".nrrd", ".nhdr")):
            first = last_lines(err + out, 1)
            raw = nrrd_to_raw(self.vin[0], w)
            if isinstance(raw, str):
                r["errors"].append("VTK peer cannot read %s (%s); raw fallback impossible: %s"
                                   % (os.path.basename(self.vin[0]), first, raw))
            else:
                self.pin = raw
                r["peer_input_note"] = ("VTK 9.1 cannot read %s (%s); the peer reads the same "
                                        "voxels as raw" % (os.path.basename(self.vin[0]), first))
                rc, out, err = self.peer_image(1, img["vtk"])
        if rc != 0:
            r["peer_unavailable"] = last_lines(err + out, 1)
            r["errors"].append("VTK peer failed: " + last_lines(err + out))
        else:
            m = re.search(r"range \[([-0-9.eE+]+), ([-0-9.eE+]+)\]", out)
            if m:
                r["vtk_range"] = [float(m.group(1)), float(m.group(2))]
                if r["vtk_range"] != [float(x) for x in r["vol2_range"]]:
                    r["errors"].append("scalar ranges differ: VOL2 %s, VTK %s (%% TF points and the "
                                       "iso value differ)" % (r["vol2_range"], r["vtk_range"]))
        if not a.no_quality:
            rc, out, err, _ = run([a.vol2, "render"] + self.vol2_common(a.ref_step) +
                                  ["-o", img["vol2_ref"], "--view", self.cam], 900)
            if rc != 0:
                r["errors"].append("vol2 reference render failed: " + last_lines(err))
            if "peer_unavailable" not in r:
                rc, out, err = self.peer_image(a.ref_step, img["vtk_ref"])
                if rc != 0:
                    r["errors"].append("VTK reference render failed: " + last_lines(err + out))
                if self.mode in ("dvr-shaded", "iso") and a.peer_ambient:
                    rc, out, err = self.peer_image(1, img["vtk_ambient"], a.peer_ambient)
                    if rc != 0:
                        r["errors"].append("VTK ambient-light render failed: " + last_lines(err + out))
        ims = {k: (read_png(p) if os.path.exists(p) else None) for k, p in img.items()}
        r["images"] = {k: p for k, p in img.items() if ims[k] is not None}
        r["psnr_vol2_vs_ref"] = psnr(ims["vol2"], ims["vol2_ref"])
        r["psnr_vtk_vs_ref"] = psnr(ims["vtk"], ims["vtk_ref"])
        r["psnr_vol2_vs_vtk"] = psnr(ims["vol2"], ims["vtk"])
        r["psnr_vol2_vs_vtk_ref"] = psnr(ims["vol2_ref"], ims["vtk_ref"])
        r["psnr_vol2_vs_vtk_ambient"] = psnr(ims["vol2"], ims["vtk_ambient"])
        r["psnr_vol2_flipped_vs_vtk"] = (psnr(ims["vol2"][::-1], ims["vtk"])
                                         if ims["vol2"] is not None else None)
        # the same, away from the silhouette (lit pixels of either image, eroded by 3 pixels)
        if ims["vol2"] is not None and ims["vtk"] is not None:
            m = interior_mask(ims["vol2"], ims["vtk"])
            for key, x, y in (("vol2_vs_ref", "vol2", "vol2_ref"), ("vtk_vs_ref", "vtk", "vtk_ref"),
                              ("vol2_vs_vtk", "vol2", "vtk")):
                r["psnr_%s_interior" % key] = psnr(ims[x], ims[y], m)
            r["interior_fraction"] = float(m.mean())
        r["image_stats"] = {k: image_stats(v) for k, v in ims.items()}
        sbs = side_by_side(ims["vol2"], ims["vtk"], os.path.join(w, "sbs_%s.png" % self.tag))
        if sbs:
            r["side_by_side"] = sbs
        return True

    def peer_image(self, step, out_png, script=None):
        cmd = self.peer_common(step, 1) + ["--out", out_png]
        if script:
            cmd[1] = script
        rc, out, err, _ = run(cmd, 900)
        if rc == 0 and not os.path.exists(out_png):
            rc, err = 1, err + "\nno image written"
        return rc, out, err

    def time_vol2(self, rnd):
        a = self.a
        cmd = [a.vol2, "bench"] + self.vol2_common(1) + ["--view", self.cam, "--frames",
                                                          str(a.frames - 1), "--orbit-step", str(a.orbit_step)]
        load = os.getloadavg()[0]
        rc, out, err, wall = run(cmd, 900)
        if rc != 0:
            self.rec["errors"].append("round %d vol2 bench failed: %s" % (rnd, last_lines(err)))
            return None
        j = [json.loads(l) for l in out.splitlines() if l.startswith("{")][-1]
        j["load1_before"] = load
        j["wall_s"] = wall
        return j

    def time_peer(self, rnd, warm):
        """The peer over VOL2's views: `warm` untimed frames (its first among them), as VOL2 had, then
        the same timed ones; the median is over those."""
        if "peer_unavailable" in self.rec:
            return None
        load = os.getloadavg()[0]
        timed = self.a.frames - 1
        rc, out, err, wall = run(self.peer_common(1, warm + timed), 900)
        m = re.search(r"^frames=(\d+) median_s=([0-9.]+) fps=([0-9.inf]+) first_frame_s=([0-9.]+)"
                      r" min_s=([0-9.]+) max_s=([0-9.]+)", out, re.M)
        if rc != 0 or not m:
            self.rec["errors"].append("round %d VTK peer failed: %s" % (rnd, last_lines(err + out)))
            if rnd == 0:
                self.rec["peer_unavailable"] = last_lines(err + out, 1)
            return None
        frames = [1000 * float(x) for x in re.findall(r"^frame \d+ azimuth=[-0-9.]+ render_s=([0-9.]+)", out, re.M)]
        kept = frames[warm:warm + timed]
        if len(kept) != timed:
            self.rec["errors"].append("round %d VTK peer gave %d frames, %d wanted" % (rnd, len(frames), warm + timed))
            return None
        return {"frames": timed, "warmup_frames": warm, "ms_median": statistics.median(kept),
                "first_frame_ms": 1000 * float(m.group(4)), "ms_min": min(kept), "ms_max": max(kept),
                "frame_ms": frames, "load1_before": load, "wall_s": wall}

    def time_to_quality(self):
        """`vol2 bench --levels --refine 16:1` through the pipeline: the quickest level (any sampling)
        within 40 dB PSNR of the converged full-resolution image, and the 16:4 adaptive level's fps."""
        a = self.a
        cmd = [a.vol2, "bench"] + self.vol2_common(1) + ["--view", self.cam, "--levels", "--refine", "16:1",
                                                          "--frames", str(a.ttq_frames), "--orbit-step",
                                                          str(a.orbit_step)]
        rc, out, err, _ = run(cmd, 1800)
        if rc != 0:
            self.rec["errors"].append("vol2 bench --levels failed: " + last_lines(err))
            return
        rows = [json.loads(l) for l in out.splitlines() if l.startswith("{")]
        rows = [x for x in rows if x.get("bench") == "levels"]
        db = lambda x: float("inf") if x.get("psnr") is None else x["psnr"]  # null: identical
        good = [x for x in rows if db(x) >= a.ttq_db]
        t = {"levels": rows, "db": a.ttq_db}
        if good:
            best = min(good, key=lambda x: x["ms_median"])
            t.update({"ms": best["ms_median"], "level": best["level"], "adaptive": best["adaptive"],
                      "psnr": db(best)})
        coarse = [x for x in rows if x["level"] == 4 and x["adaptive"] in ("full", "partial")]
        if coarse:
            c = max(coarse, key=lambda x: x["fps"])
            t.update({"coarse_fps": c["fps"], "coarse_adaptive": c["adaptive"], "coarse_psnr": db(c)})
        self.rec["ttq"] = t

    def summarize(self):
        r = self.rec
        v = [x["vol2"]["ms_median"] for x in r["rounds"] if x.get("vol2")]
        p = [x["vtk"]["ms_median"] for x in r["rounds"] if x.get("vtk")]
        spc = [x["vol2"]["samples_per_s_per_core"] for x in r["rounds"] if x.get("vol2")]
        if v:
            r["vol2_ms"] = statistics.median(v)
            r["vol2_ms_spread"] = [min(v), max(v)]
            r["vol2_fps"] = 1000 / r["vol2_ms"]
            r["vol2_samples_per_s_per_core"] = statistics.median(spc)
            r["vol2_fraction_of_bound"] = r["vol2_samples_per_s_per_core"] / BOUND
            last = [x["vol2"] for x in r["rounds"] if x.get("vol2")][-1]
            for k in ("samples_per_frame", "skipped_per_frame", "rays_per_s", "peak_rss_mib",
                      "render_bytes_per_voxel"):
                r["vol2_" + k] = last.get(k)
        if p:
            r["vtk_ms"] = statistics.median(p)
            r["vtk_ms_spread"] = [min(p), max(p)]
            r["vtk_fps"] = 1000 / r["vtk_ms"]
            r["vtk_first_frame_ms"] = statistics.median(
                [x["vtk"]["first_frame_ms"] for x in r["rounds"] if x.get("vtk")])
        if v and p:
            r["ratio_vtk_over_vol2"] = r["vtk_ms"] / r["vol2_ms"]
        # the full-resolution frame of the timing runs is as close as can be to itself: the time to
        # quality is at most that frame's (the levels' own 1-pixel frames time a little slower)
        t = r.get("ttq")
        if t is not None and v and (not t.get("ms") or r["vol2_ms"] < t["ms"]):
            t.update({"ms": r["vol2_ms"], "level": 1, "adaptive": "off", "psnr": float("inf"), "full_frame": True})
        if p and r.get("ttq", {}).get("ms"):
            r["ttq"]["vtk_over_ttq"] = r["vtk_ms"] / r["ttq"]["ms"]
        return r


def fmt(x, spec="%.1f"):
    if x is None:
        return "-"
    if x == float("inf"):
        return "inf"
    return spec % x


def table(recs):
    h = ("| case | mode (VOL2 / VTK) | VOL2 ms | VTK ms | VOL2 fps | VTK fps | ratio VTK/VOL2 "
         "| VOL2 Msamples/s/core | of 0.4 G bound | PSNR VOL2 vs own ref | PSNR VTK vs own ref "
         "| PSNR VOL2 vs VTK | PSNR VOL2 vs VTK, both 1/8 step | PSNR VOL2 vs VTK, VTK light ambient 1 |")
    lines = [h, "|" + "---|" * (h.count("|") - 1)]
    notes = []
    for r in recs:
        pm = r["peer_mode"] + (" (emulated)" if r["peer_mode"] == "iso" else "")
        dims = "x".join(str(d) for d in r.get("dims", [])) or "?"
        name = "%s %s" % (r["case"], dims)
        if r.get("peer_input_note"):
            if r["peer_input_note"] not in notes:
                notes.append(r["peer_input_note"])
            name += " [%d]" % (notes.index(r["peer_input_note"]) + 1)
        vms = fmt(r.get("vol2_ms"))
        if r.get("vol2_ms_spread") and len(r["rounds"]) > 1:
            vms += " (%s..%s)" % tuple(fmt(x) for x in r["vol2_ms_spread"])
        if "peer_unavailable" in r:
            tms = "peer failed: " + r["peer_unavailable"].replace("|", "/")[:80]
        else:
            tms = fmt(r.get("vtk_ms"))
            if r.get("vtk_ms_spread") and len(r["rounds"]) > 1:
                tms += " (%s..%s)" % tuple(fmt(x) for x in r["vtk_ms_spread"])
        spc = r.get("vol2_samples_per_s_per_core")
        db = lambda k: fmt(r.get(k), "%.1f dB")
        lines.append("| %s | %s / %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            name, r["mode"], pm, vms, tms, fmt(r.get("vol2_fps")), fmt(r.get("vtk_fps")),
            fmt(r.get("ratio_vtk_over_vol2"), "%.2f"), fmt(spc / 1e6 if spc else None, "%.0f"),
            fmt(100 * r["vol2_fraction_of_bound"] if spc else None, "%.0f%%"),
            db("psnr_vol2_vs_ref"), db("psnr_vtk_vs_ref"), db("psnr_vol2_vs_vtk"),
            db("psnr_vol2_vs_vtk_ref"), db("psnr_vol2_vs_vtk_ambient")))
    for i, n in enumerate(notes):
        lines.append("")
        lines.append("[%d] %s" % (i + 1, n))
    return "\n".join(lines)


def ttq_table(recs):
    h = ("| case | mode | VTK full-res ms | VOL2 full-res ms | VOL2 time to 40 dB, ms (level, sampling, PSNR) "
         "| VTK ms / VOL2 time to 40 dB | 16:4 adaptive fps (sampling, PSNR) |")
    lines = [h, "|" + "---|" * (h.count("|") - 1)]
    for r in recs:
        t = r.get("ttq")
        if not t:
            continue
        if not t.get("ms"):
            ms = "never within %g dB" % t["db"]
        elif t.get("full_frame"):
            ms = "%s (the full-resolution frame)" % fmt(t["ms"])
        else:
            ms = "%s (%d px, %s, %s)" % (fmt(t["ms"]), t["level"], t["adaptive"], fmt(t["psnr"], "%.1f dB"))
        cf = ("%s (%s, %s)" % (fmt(t["coarse_fps"]), t["coarse_adaptive"], fmt(t["coarse_psnr"], "%.1f dB"))
              if t.get("coarse_fps") else "-")
        lines.append("| %s %s | %s | %s | %s | %s | %s | %s |" % (
            r["case"], "x".join(str(d) for d in r.get("dims", [])), r["mode"], fmt(r.get("vtk_ms")),
            fmt(r.get("vol2_ms")), ms, fmt(t.get("vtk_over_ttq"), "%.1f"), cf))
    return "\n".join(lines)


def scaling(a):
    """Frame time as the work grows, both renderers: image size on ml256, volume size at 512x512 (dvr)."""
    runs = [("image", "ml256", n) for n in a.scale_sizes] + [("volume", "ml%d" % n, a.size) for n in a.scale_volumes]
    ensure_synthetic(a.work, sorted({name for _, name, _ in runs}))
    out = []
    for axis, name, size in runs:
        n = int(name[2:])
        f = os.path.join(a.work, name + ".raw")
        dims = "%d,%d,%d" % (n, n, n)
        vin = [f, "--raw-dims", dims, "--raw-type", "uint8"]
        pin = ["--raw", f, "--dims", str(n), str(n), str(n), "--type", "uint8"]
        cam = os.path.join(a.work, "cam_scale_%s.json" % name)
        common = vin + ["--mode", "dvr", "--tf", "default", "--step", "1", "--size", "%dx%d" % (size, size),
                        "--threads", str(a.threads)]
        rec = {"bench": "scaling", "axis": axis, "case": name, "voxels": n ** 3, "size": size,
               "pixels": size * size}
        rc, _, err, _ = run([a.vol2, "render"] + vin + ["--size", "64x64", "--write-view", cam, "-o",
                                                        os.path.join(a.work, "scale_view.png")], 600)
        if rc != 0:
            rec["error"] = "vol2 render failed: " + last_lines(err)
            out.append(rec)
            continue
        log("scaling %s %s %dx%d (load %.2f)" % (axis, name, size, size, os.getloadavg()[0]))
        rc, o, err, _ = run([a.vol2, "bench"] + common + ["--view", cam, "--frames", str(a.scale_frames - 1),
                                                          "--orbit-step", str(a.orbit_step)], 1800)
        js = [json.loads(l) for l in o.splitlines() if l.startswith("{")] if rc == 0 else []
        warm, timed = (js[-1]["warmup_frames"] if js else 1), a.scale_frames - 1
        if js:
            rec["vol2_ms"] = js[-1]["ms_median"]  # through the pipeline, as in the main table
            rec["vol2_peak_rss_mib"] = js[-1].get("peak_rss_mib")
            rec["vol2_render_bytes_per_voxel"] = next(
                (j["render_bytes_per_voxel"] for j in js if "render_bytes_per_voxel" in j), None)
        else:
            rec["error"] = "vol2 bench failed: " + last_lines(err)
        rc, o, err, _ = run(["/usr/bin/python3", PEER] + pin + [
            "--mapper", "fixed", "--mode", "composite", "--sample-distance", "1", "--threads", str(a.threads),
            "--size", str(size), str(size), "--frames", str(warm + timed), "--step", str(a.orbit_step),
            "--view", cam], 1800)
        frames = [1000 * float(x) for x in re.findall(r"^frame \d+ azimuth=[-0-9.]+ render_s=([0-9.]+)", o, re.M)]
        if len(frames) == warm + timed:  # the same views as VOL2's timed frames, after as many untimed
            rec["vtk_ms"] = statistics.median(frames[warm:])
        else:
            rec["vtk_error"] = last_lines(err + o)
        rec["load1"] = os.getloadavg()[0]
        out.append(rec)
    return out


def scaling_table(rows):
    h = ("| grows | volume | image | VOL2 ms | VTK ms | ratio VTK/VOL2 | VOL2 render bytes/voxel "
         "| VOL2 peak RSS (MiB) |")
    lines = [h, "|" + "---|" * (h.count("|") - 1)]
    for r in rows:
        n = int(round(r["voxels"] ** (1 / 3)))
        ratio = r["vtk_ms"] / r["vol2_ms"] if r.get("vtk_ms") and r.get("vol2_ms") else None
        lines.append("| %s | %d^3 | %d^2 | %s | %s | %s | %s | %s |" % (
            r["axis"], n, r["size"], fmt(r.get("vol2_ms")), fmt(r.get("vtk_ms")), fmt(ratio, "%.2f"),
            fmt(r.get("vol2_render_bytes_per_voxel"), "%.2f"), fmt(r.get("vol2_peak_rss_mib"), "%.0f")))
    return "\n".join(lines)


def scaling_plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, axis, key, label in ((axes[0], "image", "pixels", "pixels (ml256, dvr)"),
                                 (axes[1], "volume", "voxels", "voxels (Marschner-Lobb N^3, dvr, 512x512)")):
        sel = [r for r in rows if r["axis"] == axis]
        for who, style in (("vol2", "o-"), ("vtk", "s--")):
            pts = [(r[key], r[who + "_ms"]) for r in sel if r.get(who + "_ms")]
            if pts:
                ax.loglog(*zip(*pts), style, label="VOL2" if who == "vol2" else "VTK fixed-point")
        ax.set_xlabel(label)
        ax.set_ylabel("median frame time (ms)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("Frame time as the work grows (2 threads each, step 1 voxel)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=90)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="small subset: ironProt and ml256, dvr and mip, 1 round")
    p.add_argument("--rounds", type=int, default=None, help="repeats of the whole set (default 2; quick 1)")
    p.add_argument("--cases", default=None, help="comma list of ml256,blobs256,ironProt,LIDC2")
    p.add_argument("--modes", default=None, help="comma list of dvr,dvr-shaded,mip,iso")
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--frames", type=int, default=10, help="orbit frames per timing run (peer count)")
    p.add_argument("--orbit-step", type=float, default=5.0)
    p.add_argument("--ref-step", type=float, default=0.125, help="step of the reference images (voxels)")
    p.add_argument("--no-quality", action="store_true", help="skip reference images and PSNR")
    p.add_argument("--vol2", default=os.path.join(REPO, "build", "vol2"))
    p.add_argument("--no-ambient-check", action="store_true",
                   help="skip the extra shaded VTK image with a white-ambient headlight")
    p.add_argument("--no-snapshot", action="store_true",
                   help="run --vol2 in place instead of a copy in WORK/bin (a rebuild mid-run "
                        "would then change or remove the binary under the benchmark)")
    p.add_argument("--work", default="/tmp/vol2-bench", help="volumes, cameras, images (not the repo)")
    p.add_argument("--jsonl", default=None, help="JSON lines output (default WORK/compare.jsonl)")
    p.add_argument("--no-ttq", action="store_true", help="skip time to quality and the 16:4 interaction level")
    p.add_argument("--ttq-frames", type=int, default=10,
                   help="orbit frames per level of the time-to-quality run (the first untimed)")
    p.add_argument("--ttq-db", type=float, default=40.0, help="PSNR the time to quality aims at")
    p.add_argument("--no-scaling", action="store_true", help="skip frame time against image and volume size")
    p.add_argument("--scale-sizes", default="256,512,1024,2048", help="image sides of the scaling run")
    p.add_argument("--scale-volumes", default="64,128,256,512", help="Marschner-Lobb sides of the scaling run")
    p.add_argument("--scale-frames", type=int, default=6, help="orbit frames per scaling run (peer count)")
    p.add_argument("--plot", default=os.path.join(REPO, "docs", "img", "scaling.png"),
                   help="the scaling plot (log-log)")
    a = p.parse_args()
    if a.quick:
        a.cases = a.cases or "ironProt,ml256"
        a.modes = a.modes or "dvr,mip"
        a.rounds = a.rounds or 1
    a.rounds = a.rounds or 2
    a.frames = max(2, a.frames)
    a.jsonl = a.jsonl or os.path.join(a.work, "compare.jsonl")
    if not os.access(a.vol2, os.X_OK):
        sys.exit("no VOL2 binary at %s (bash scripts/build.sh)" % a.vol2)
    if not a.no_snapshot:
        a.vol2 = snapshot(a.vol2, os.path.join(a.work, "bin"))
    if not os.path.exists(PEER):
        sys.exit("no VTK peer at %s" % PEER)
    os.makedirs(a.work, exist_ok=True)
    a.peer_ambient = None if a.no_ambient_check else ambient_peer(a.work)
    all_cases = cases(a.work)
    names = a.cases.split(",") if a.cases else list(all_cases)
    modes = a.modes.split(",") if a.modes else list(MODES)
    for n in names:
        if n not in all_cases:
            sys.exit("unknown case %s (%s)" % (n, ",".join(all_cases)))
    for m in modes:
        if m not in MODES:
            sys.exit("unknown mode %s (%s)" % (m, ",".join(MODES)))
    ensure_synthetic(a.work, names)
    t0 = time.time()
    work = []
    for n in names:
        vin, pin, desc = all_cases[n]
        missing = [f for f in vin[:1] if not os.path.exists(f)]
        for m in modes:
            c = Case(n, m, vin, pin, desc, a)
            if missing:
                c.rec["errors"].append("missing input " + missing[0])
                c.rec["peer_unavailable"] = "input missing"
            work.append(c)
    for c in work:
        if c.rec["errors"]:
            continue
        log("prepare %s (load %.2f)" % (c.tag, os.getloadavg()[0]))
        c.ok = c.prepare()
    for rnd in range(a.rounds):
        for c in work:
            if not getattr(c, "ok", False):
                continue
            log("round %d/%d %s (load %.2f)" % (rnd + 1, a.rounds, c.tag, os.getloadavg()[0]))
            v = c.time_vol2(rnd)
            t = c.time_peer(rnd, v["warmup_frames"] if v else 1)
            c.rec["rounds"].append({"round": rnd, "vol2": v, "vtk": t})
    if not a.no_ttq:
        for c in work:
            if getattr(c, "ok", False) and c.mode in ("dvr", "dvr-shaded", "mip"):
                log("time to quality %s (load %.2f)" % (c.tag, os.getloadavg()[0]))
                c.time_to_quality()
    scale = []
    if not a.no_scaling:
        a.scale_sizes = [int(x) for x in a.scale_sizes.split(",")]
        a.scale_volumes = [int(x) for x in a.scale_volumes.split(",")]
        scale = scaling(a)
        if any(r.get("vol2_ms") or r.get("vtk_ms") for r in scale):
            scaling_plot(scale, a.plot)
    recs = [c.summarize() for c in work]
    stamp = datetime.datetime.now().isoformat(timespec="seconds")
    with open(a.jsonl, "w") as f:
        for r in recs:
            r["date"] = stamp
            f.write(json.dumps(r) + "\n")
        for r in scale:
            r["date"] = stamp
            f.write(json.dumps(r) + "\n")
    print(table(recs))
    if any(r.get("ttq") for r in recs):
        print()
        print("### Time to quality and interaction (through the pipeline)")
        print()
        print(ttq_table(recs))
    if scale:
        print()
        print("### Cost as the work grows (dvr, default ramp, step 1 voxel)")
        print()
        print("![frame time against image and volume size](../docs/img/%s)" % os.path.basename(a.plot))
        print()
        print(scaling_table(scale))
    errs = [(r["case"], r["mode"], e) for r in recs for e in r["errors"]]
    if errs:
        print()
        for c, m, e in errs:
            print("- %s %s: %s" % (c, m, e))
    log("wrote %s (%.0f s)" % (a.jsonl, time.time() - t0))


if __name__ == "__main__":
    main()
