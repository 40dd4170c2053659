"""Render a report page with headless Chromium to a full-page PNG, to look at it as a
reader's browser shows it (``make report-png``)."""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

BROWSERS = ("chromium", "chromium-browser", "google-chrome")
WIDTH = 1280
MAX_HEIGHT = 30000  # px; the page is cropped to its content afterwards


def render(page: Path, out: Path) -> Path:
    browser = next((b for b in BROWSERS if shutil.which(b)), None)
    if browser is None:
        sys.exit("no Chromium found; install it (Debian: apt-get install chromium)")
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "page.png"
        cmd = [
            browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
            "--hide-scrollbars", "--allow-file-access-from-files",
            f"--window-size={WIDTH},{MAX_HEIGHT}", f"--screenshot={raw}",
            page.resolve().as_uri(),
        ]  # fmt: skip
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        if done.returncode != 0 or not raw.exists():
            sys.exit(f"{browser} failed ({done.returncode}): {done.stderr[-2000:]}")
        image = np.asarray(Image.open(raw).convert("RGB"))
    rows = np.flatnonzero((image < 250).any(axis=(1, 2)))
    bottom = min(image.shape[0], int(rows[-1]) + 40) if len(rows) else image.shape[0]
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image[:bottom]).save(out)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("page", type=Path, help="index.html of a report")
    parser.add_argument("out", type=Path, help="PNG to write")
    args = parser.parse_args()
    if not args.page.exists():
        sys.exit(f"{args.page}: no such page; build it with `fdd report` first")
    print(render(args.page, args.out))


if __name__ == "__main__":
    main()
