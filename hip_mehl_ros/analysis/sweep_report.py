"""``hip-mehl report SWEEP_DIR``: the annual wear rate and p_max of a sweep against each
swept parameter, one line per input bag (PNG), and the table as a page."""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np

from hip_mehl_ros.analysis.figures import pyplot
from hip_mehl_ros.analysis.sweep import COLUMNS, read_table
from hip_mehl_ros.errors import HipMehlError


def is_sweep(path: Path) -> bool:
    return (Path(path) / 'results.parquet').is_file()


def sweep_report(sweep_dir: str | Path, out: str | Path | None = None) -> Path:
    """Figures ``<parameter>.png`` and ``index.html`` of a sweep's results table."""
    sweep_dir = Path(sweep_dir)
    rows = read_table(sweep_dir / 'results.parquet')
    swept = [k for k in (rows[0] if rows else {}) if k not in COLUMNS]
    ok = [r for r in rows if r['status'] == 'ok']
    if not ok:
        msg = f'{sweep_dir}: no finished case to report'
        raise HipMehlError(msg)
    out = Path(out) if out is not None else sweep_dir / 'report'
    out.mkdir(parents=True, exist_ok=True)
    plt = pyplot()

    figures = []
    for name in swept:
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8), dpi=100)
        for bag in sorted({r['bag'] for r in ok}):
            mine = sorted((r for r in ok if r['bag'] == bag), key=lambda r: r[name])
            x = np.array([r[name] for r in mine])
            label = Path(bag).name
            a.plot(x, [r['annual_rate'] for r in mine], 'o-', label=label)
            b.plot(x, [r['p_max'] / 1e6 for r in mine], 'o-', label=label)
        a.set_ylabel('wear of the last cycle x 1e6, mm$^3$/year')
        b.set_ylabel('p_max, MPa')
        for ax in (a, b):
            ax.set_xlabel(name)
            ax.grid(alpha=0.3)
        a.legend(fontsize=7)
        fig.tight_layout()
        f = out / f'{name}.png'
        fig.savefig(f)
        plt.close(fig)
        figures.append(f)
    head = ''.join(
        f'<th>{html.escape(c)}</th>'
        for c in ('bag', *swept, 'status', 'cycles', 'annual_rate', 'p_max', 'h_min')
    )
    body = ''.join(
        '<tr>'
        + ''.join(
            f'<td>{html.escape(str(v))}</td>'
            for v in (
                Path(r['bag']).name,
                *[r[k] for k in swept],
                r['status'] + (f': {r["error"]}' if r['error'] else ''),
                r['cycles'],
                f'{r["annual_rate"]:.3f}' if r['annual_rate'] is not None else '',
                f'{r["p_max"] / 1e6:.3f} MPa' if r['p_max'] is not None else '',
                f'{r["h_min"] * 1e9:.1f} nm' if r['h_min'] is not None else '',
            )
        )
        + '</tr>'
        for r in rows
    )
    imgs = ''.join(f'<p><img src="{f.name}" alt="{f.stem}"></p>' for f in figures)
    page = out / 'index.html'
    page.write_text(
        f'<!doctype html><meta charset="utf-8"><title>sweep {html.escape(sweep_dir.name)}'
        f'</title><h1>Sweep {html.escape(sweep_dir.name)}</h1>{imgs}'
        f'<table border="1" cellpadding="3"><tr>{head}</tr>{body}</table>'
        f'<p>{len(ok)} of {len(rows)} cases finished; parameters of each case in '
        f'results.parquet ({html.escape(json.dumps(swept))} swept).</p>'
    )
    return page
