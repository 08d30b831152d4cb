#!/usr/bin/python3
"""Table, plot and image strips of `vol2 bench --levels` (the paper's Plate 1
trade-off between frame rate and image quality per refinement level).

usage: plot_levels.py LEVELS.jsonl IMAGES_DIR IMG_DIR OUT.md MACHINE
IMAGES_DIR holds one folder per data set name with the bench's level-*.png.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

VARIANTS = ("off", "full", "partial")


def psnr_text(p):
    return "identical" if p is None else f"{p:.1f}"


def table(rows, name):
    lines = [f"### {name}: {rows[0]['file']}, {rows[0]['mode']}, {rows[0]['size'][0]}x{rows[0]['size'][1]}", "",
             "| level (px) | sampling | frames/s | ms | rays / frame | rays saved / frame | PSNR (dB) |",
             "|---:|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        sampling = "every sample" if r["adaptive"] == "off" else f"{r['adaptive']} subdivision from {r['adaptive_from']}"
        lines.append(f"| {r['level']} | {sampling} | {r['fps']:.1f} | {r['ms_median']:.1f} | "
                     f"{r['rays_per_frame']:.0f} | {r['rays_saved_per_frame']:.0f} | {psnr_text(r['psnr'])} |")
    return lines


def plot(by_name, img_dir):
    fig, axes = plt.subplots(1, len(by_name), figsize=(4.2 * len(by_name), 3.4), dpi=100, squeeze=False)
    for ax, (name, rows) in zip(axes[0], by_name.items()):
        top = max((r["psnr"] for r in rows if r["psnr"] is not None), default=60) + 5
        for variant in VARIANTS:
            pts = [r for r in rows if r["adaptive"] == variant or (r["adaptive"] == "off" and r["level"] == 16)]
            pts = [r for r in pts if r["adaptive"] == variant or variant != "off"]
            pts.sort(key=lambda r: -r["level"])
            ys = [top if r["psnr"] is None else r["psnr"] for r in pts]
            ax.plot([r["fps"] for r in pts], ys, marker="o", label="every sample" if variant == "off" else variant)
            for r, y in zip(pts, ys):
                ax.annotate(str(r["level"]), (r["fps"], y), fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("frames / s")
        ax.set_ylabel("PSNR against converged (dB)")
        ax.set_title(f"{name} ({rows[0]['mode']})", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(img_dir, "plate1_tradeoff.png"))
    plt.close(fig)


def strips(by_name, images_dir, img_dir):
    levels = sorted({r["level"] for rows in by_name.values() for r in rows}, reverse=True)
    for name in by_name:
        fig, axes = plt.subplots(2, len(levels), figsize=(2.2 * len(levels), 4.6), dpi=100, squeeze=False)
        for row, variant in enumerate(("off", "partial")):
            for col, level in enumerate(levels):
                ax = axes[row][col]
                ax.axis("off")
                v = "off" if level == levels[0] else variant
                path = os.path.join(images_dir, name, f"level-{by_name[name][0]['mode']}-{v}-{level}.png")
                if os.path.exists(path):
                    ax.imshow(mpimg.imread(path))
                label = "every sample" if v == "off" else "partial"
                ax.set_title(f"{level} px, {label}", fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(img_dir, f"plate1_levels_{name}.png"))
        plt.close(fig)


def main():
    jsonl, images_dir, img_dir, out_md, machine = sys.argv[1:6]
    rows = [json.loads(line) for line in open(jsonl) if line.strip()]
    by_name = {}
    for r in rows:
        by_name.setdefault(r["name"], []).append(r)
    os.makedirs(img_dir, exist_ok=True)
    plot(by_name, img_dir)
    strips(by_name, images_dir, img_dir)
    md = ["# Refinement levels: frame rate against image quality (paper Plate 1)", "",
          f"Made by `bash bench/levels.sh` on {machine}. Each level is rendered through the whole pipeline",
          "(default shape) over an orbit of frames, on its own: *every sample* casts one ray per sample of",
          "the level; *full* / *partial subdivision* start where a viewer starts that level (four times its",
          "spacing, at most 16: 16 -> 8, 16 -> 4, 8 -> 2, 4 -> 1) and refine down to the level where",
          "neighbouring samples differ by more than 0.02 (or, partial subdivision, a sample peaks by more than",
          "0.02 along its lattice line; or they crossed different isosurfaces).",
          "PSNR is against the converged full-resolution image of the same view (mean squared error over",
          "the orbit). While the view moves a viewer shows 16 -> 4; in a pause, adaptively 4 -> 1, or",
          "every sample level by level (successive refinement reuses the coarser samples, so the pause",
          "costs less than these stand-alone levels).", "",
          "![frames/s against PSNR](../docs/img/plate1_tradeoff.png)", ""]
    for name, rs in by_name.items():
        md += table(rs, name) + ["", f"![levels of {name}](../docs/img/plate1_levels_{name}.png)", ""]
    with open(out_md, "w") as f:
        f.write("\n".join(md))


if __name__ == "__main__":
    main()
