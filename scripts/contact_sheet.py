#!/usr/bin/env python3
"""A contact sheet of run folders' plots: one row per folder, one thumbnail per PNG.

Usage: ``scripts/contact_sheet.py OUT.png LABEL=FOLDER [LABEL=FOLDER ...]``. Each folder is a
``simulate``, ``sweep`` or ``montecarlo`` output; its PNGs are shown in the order a run writes
them. The sheet is saved as a 128-colour palette PNG, about 400 kB for three dozen plots.
This is how ``docs/figures/issue21_contact_sheet.png`` was made (the runs listed in its
caption in docs/figures/README.md).
"""

from pathlib import Path
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402

ORDER = ("altitude", "elevation", "engagements", "groundtrack", "stations", "beam",
         "campaign", "sweep", "montecarlo")
THUMB_IN = 4.0  # each thumbnail's width (inches at the sheet's DPI)
#: 600-pixel thumbnails: a title's first line and the axis labels can be read.
DPI = 150


def main(argv) -> int:
    out, pairs = Path(argv[0]), [a.split("=", 1) for a in argv[1:]]
    rows = []
    for label, folder in pairs:
        pngs = sorted(Path(folder).glob("*.png"),
                      key=lambda p: ORDER.index(p.stem) if p.stem in ORDER else 99)
        rows.append((label, pngs))
    cols = max(len(p) for _, p in rows)
    size_in = (THUMB_IN * cols, 0.72 * THUMB_IN * len(rows))
    fig, axes = plt.subplots(len(rows), cols, figsize=size_in, squeeze=False, dpi=DPI)
    for r, (label, pngs) in enumerate(rows):
        for c in range(cols):
            ax = axes[r, c]
            ax.axis("off")
            if c < len(pngs):
                ax.imshow(plt.imread(pngs[c]))
                ax.set_title(f"{label}: {pngs[c].name}", fontsize=7)
    fig.tight_layout(pad=0.3)
    fig.savefig(out, dpi=DPI)
    plt.close(fig)
    sheet = Image.open(out).convert("RGB").quantize(128, method=Image.Quantize.FASTOCTREE)
    sheet.save(out, optimize=True)
    print(f"{out}: {out.stat().st_size / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
