"""`hapticsim report`: the five-link device evaluated as its paper does, in one HTML page.

Runs the evaluation (workspace, maximum force, bandwidth, resolution) and the parasitic-force
experiment, and writes DIR/index.html with every figure and a table of hapticsim's figures beside the
paper's, plus DIR/report.json with all the numbers.
"""

import html
import time
from pathlib import Path

from hapticsim.diagrams.files import write_atomically, write_json

PAPER = "Design of a new five-link haptic device considering its dynamics"


class Progress:
    """One line per step on stderr, with the elapsed time, so a long run shows where it is."""

    def __init__(self, stream=None):
        import sys

        self._stream = stream or sys.stderr
        self._start = time.monotonic()

    def __call__(self, message: str) -> None:
        print(f"[{time.monotonic() - self._start:6.1f} s] {message}", file=self._stream, flush=True)


def _fmt(value, digits=3):
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def comparison_rows(evaluation: dict, parasitic: dict) -> list[tuple[str, str, str, str]]:
    """(quantity, paper, hapticsim, how it was obtained) for the report's table."""
    ext = evaluation["workspace_m"]
    best = evaluation["max_continuous_force_N"]
    manip = evaluation["max_manipulability_force_N"]
    bw = evaluation["bandwidth_Hz"]
    cases = parasitic["cases"]
    return [
        ("Workspace (x, y, z)", "60 x 30 x 80 cm",
         " x ".join(f"{100 * e:.0f}" for e in ext) + f" cm ({evaluation['workspace_volume_m3'] * 1e3:.0f} L)",
         "reachable points within the joint limits and the singularity margin"),
        ("Maximum continuous force, best point", "14 N",
         f"{max(best.values()):.1f} N (" + ", ".join(f"{k} {v:.1f}" for k, v in best.items()) + ")",
         "largest force per direction anywhere in the workspace, 5 A per channel, gravity compensated"),
        ("Maximum force at maximum manipulability", "5-6 N per direction",
         f"{min(manip.values()):.1f}-{max(manip.values()):.1f} N (" + ", ".join(f"{k} {v:.1f}" for k, v in manip.items()) + ")",
         "at the configuration of largest |det J|"),
        ("Force bandwidth (-3 dB)", "70 Hz (y)", ", ".join(f"{k} {_fmt(v)} Hz" for k, v in bw.items()),
         "stepped sine on the clamped handle through the whole chain"),
        ("Force resolution", "0.007 N (y)", f"{_fmt(evaluation['force_resolution_N'])} N",
         "smallest command step giving a distinguishable measured step (12-bit DAC)"),
        ("Parasitic force peak: none -> dynamics", "1.5 N -> 1.0 N",
         f"{cases['none']['peak_N']:.2f} N -> {cases['dynamics']['peak_N']:.2f} N",
         "linear stage dragging the handle along x, zero force commanded"),
        ("Parasitic tail: none -> dynamics + Coulomb", "0.8 N -> 0.4 N",
         f"{cases['none']['tail_N']:.2f} N -> {cases['dynamics+coulomb']['tail_N']:.2f} N",
         "mean |F_x| at constant stage speed"),
        ("Ringing with friction compensation", "appears (blamed on measurement delay)",
         f"{cases['dynamics+coulomb']['ringing_N']:.3f} N (none: {cases['none']['ringing_N']:.3f} N)",
         "oscillation of F_x about its mean in the tail"),
    ]


def render_html(evaluation: dict, parasitic: dict, figures: dict[str, str], notes: list[str]) -> str:
    """The report page; figures maps a caption to a PNG file name beside index.html."""
    rows = "\n".join(
        "<tr>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>"
        for row in comparison_rows(evaluation, parasitic)
    )
    figs = "\n".join(
        f'<figure><img src="{html.escape(name)}" alt="{html.escape(caption)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        for caption, name in figures.items()
    )
    note_items = "\n".join(f"<li>{html.escape(n)}</li>" for n in notes)
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>hapticsim report: five-link device</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }}
table {{ border-collapse: collapse; width: 100%; }}
td, th {{ border: 1px solid #ccc; padding: 4px 8px; text-align: left; vertical-align: top; }}
th {{ background: #eee; }}
figure {{ display: inline-block; margin: 1em 0.5em; max-width: 100%; }}
img {{ max-width: 100%; }}
figcaption {{ font-size: 90%; color: #555; }}
</style></head><body>
<h1>Five-link haptic device: hapticsim beside the paper</h1>
<p>Reference: <em>{html.escape(PAPER)}</em>. Numbers on the right are hapticsim's, from the built-in
device parameters (<code>hapticsim params five-link</code>); all of them are in <code>report.json</code>.</p>
<table><tr><th>Quantity</th><th>Paper</th><th>hapticsim</th><th>How</th></tr>
{rows}
</table>
<h2>Notes</h2><ul>{note_items}</ul>
<h2>Figures</h2>
{figs}
</body></html>
"""


def write_report(out_dir, evaluation: dict, parasitic: dict, figures: dict[str, str], notes: list[str]) -> Path:
    out_dir = Path(out_dir)
    write_json(out_dir / "report.json", {"evaluation": evaluation, "parasitic_force": parasitic})
    page = render_html(evaluation, parasitic, figures, notes)
    return write_atomically(out_dir / "index.html", lambda tmp: tmp.write_text(page))



