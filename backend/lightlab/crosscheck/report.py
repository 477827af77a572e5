"""The cross-check's HTML report: a summary table, then each scene worst first, with the
browser's, the reference's and Mesa's images side by side, the diff heatmaps and the figures."""

from __future__ import annotations

import html
import math
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..compare import Comparison
    from .run import CrossResult

_STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px; color: #1d2330; background: #f6f7f9; }
h1 { font-size: 22px; margin: 0 0 4px; } h2 { font-size: 17px; margin: 0 0 8px; }
.meta { color: #5b6475; margin-bottom: 16px; }
table { border-collapse: collapse; background: #fff; }
th, td { padding: 4px 10px; border-bottom: 1px solid #e3e6eb; text-align: right; white-space: nowrap; }
th:first-child, td:first-child { text-align: left; }
.ok { color: #137333; font-weight: 600; } .bad { color: #c5221f; font-weight: 600; }
section { background: #fff; border: 1px solid #e3e6eb; border-radius: 6px; padding: 14px; margin: 18px 0; }
section.fail { border-color: #c5221f; }
.images { display: flex; flex-wrap: wrap; gap: 12px; margin: 10px 0; }
figure { margin: 0; } figcaption { font-size: 12px; color: #5b6475; text-align: center; }
figure img { display: block; width: 256px; image-rendering: pixelated; border: 1px solid #ccd1d9; background: #000; }
.legend span { display: inline-block; width: 10px; height: 10px; margin: 0 4px 0 12px; vertical-align: middle; }
.error { color: #c5221f; font-weight: 600; }
"""


def _fmt_psnr(c: Comparison) -> str:
    return "inf" if math.isinf(c.psnr) else f"{c.psnr:.1f}"


def _figures(c: Comparison | None) -> str:
    if c is None:
        return "<td colspan=5>—</td>"
    verdict = '<span class="ok">agree</span>' if c.agree else '<span class="bad">disagree</span>'
    return (f"<td>{verdict} {100 * c.matching_fraction:.3f}%</td><td>{c.non_matching_inside}</td>"
            f"<td>{c.max_channel_difference}</td><td>{c.mean_absolute_error:.3f}</td><td>{_fmt_psnr(c)}</td>")


def write_report(results: list[CrossResult], path: Path) -> None:
    """Write the report for `results` (already in report order) to `path`."""
    failed = [r for r in results if not r.agree]
    rows: list[str] = []
    for r in results:
        name = f'<a href="#s{len(rows)}">{html.escape(r.name)}</a>'
        status = '<span class="ok">agree</span>' if r.agree else '<span class="bad">FAIL</span>'
        rows.append(f"<tr><td>{name}</td><td>{status}</td>{_figures(r.comparisons.get('browser'))}"
                    f"{_figures(r.comparisons.get('opengl'))}</tr>")
    sections = []
    for i, r in enumerate(results):
        figures = "".join(
            f'<figure><img src="{html.escape(file)}" alt="{html.escape(label)}">'
            f"<figcaption>{html.escape(label)}</figcaption></figure>"
            for label, file in r.images.items()
        )
        details = "".join(
            f"<tr><td>{html.escape(label)} vs reference</td><td>{c.summary()}</td></tr>"
            for label, c in r.comparisons.items()
        )
        error = f'<p class="error">{html.escape(r.error)}</p>' if r.error else ""
        notes = "".join(f"<p>{html.escape(n)}</p>" for n in r.notes)
        sections.append(
            f'<section id="s{i}" class="{"ok" if r.agree else "fail"}"><h2>{html.escape(r.name)} '
            f'<small>({html.escape(r.source)})</small></h2>{error}<div class="images">{figures}</div>'
            f"<table>{details}</table>{notes}</section>"
        )
    when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    verdict = (f'<span class="bad">{len(failed)} of {len(results)} scenes disagree</span>' if failed
               else f'<span class="ok">all {len(results)} scenes agree</span>')
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Lighting Lab cross-check</title>
<style>{_STYLE}</style></head><body>
<h1>Cross-check: browser (WebGL2) and Mesa vs the reference renderer</h1>
<p class="meta">{when} · {verdict} · rule: 3x3 neighborhood, 3/255, at least 99.9% matching, none inside a triangle</p>
<p class="legend">heatmaps:<span style="background:#00c8ff"></span>differs, within tolerance
<span style="background:#ffdc00"></span>non-matching on an edge<span style="background:#ff0028"></span>non-matching
inside a triangle</p>
<table><thead><tr><th>scene</th><th>verdict</th><th>browser: matching</th><th>inside</th><th>max diff</th>
<th>MAE</th><th>PSNR</th><th>opengl: matching</th><th>inside</th><th>max diff</th><th>MAE</th><th>PSNR</th></tr></thead>
<tbody>{"".join(rows)}</tbody></table>
{"".join(sections)}
</body></html>
"""
    path.write_text(page, encoding="utf-8")
