"""Add R14's entries to the finest-stable-grid table and re-key the G13/G14 entries.

    PYTHONPATH=src python docs/scripts/regularised_grid_table.py [--r14] [--bisect A14]
        [--only R14/second/mc]

R14 changed two sources the table keys hash (couette/kernels.py: the regularised rates of
R14, behind a branch not taken by other levels; stability/dispersion.py: R14's diffusion
term, zero for other levels), so every shipped entry became stale although G13's and G14's
values cannot change.  Rather than recomputing them (45 min), this script recomputes a
sample of G13/G14/A14 nodes (they must agree bit for bit, else it stops), keeps their values
under the new keys (a few seconds) and, with ``--r14``, bisects R14's nodes and edge
midpoints like ``table.generate`` (about 4 s per node at the inelastic end, tens of minutes
in all).  Without ``--r14`` R14 has no table entries and ``check_grid`` bisects for it
(``table.missing_entries``).
``python -m granhydro.couette.stability.table`` regenerates the whole table from scratch.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from granhydro.couette.stability import _grid_table as old
from granhydro.couette.stability import table as T

SAMPLES = [("G14", "second", "mc", 5, 2), ("G14", "linear", "central", 2, 4),
           ("G13", "second", "none", 7, 0), ("G14", "second", "minmod", 4, 6),
           ("A14", "exact", "mc", 5, 2)]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--r14", action="store_true", help="also bisect R14's entries")
    ap.add_argument("--bisect", nargs="+", default=[], metavar="LEVEL",
                    help="bisect these levels' entries (e.g. A14; --r14 = --bisect R14)")
    ap.add_argument("--only", default=None, metavar="LEVEL/SOURCES/SCHEME",
                    help="bisect only this entry (e.g. R14/second/mc, the default of an R14 "
                         "case) and keep the others as they are")
    args = ap.parse_args()
    redo = set(args.bisect) | ({"R14"} if args.r14 else set())
    only = None if args.only is None else tuple(args.only.split("/"))
    if only is not None:
        redo = {only[0]}
    E, X = np.array(T.E_GRID), np.array(T.INV_ST_GRID)
    for lev, src, sch, i, j in SAMPLES:
        v = T._compute(lev, src, sch, E[i], X[j])
        ref = old.TABLE[(lev, src, sch)][0][i][j]
        if not (v == ref or (math.isnan(v) and math.isnan(ref))):
            raise SystemExit(f"{lev}/{src}/{sch} at e={E[i]}, 1/St={X[j]}: {v} != {ref}")
    Em, Xm = 0.5 * (E[1:] + E[:-1]), 0.5 * (X[1:] + X[:-1])
    # entries kept under the new keys: the sampled levels (checked bit for bit above) and the
    # entries of any other level whose stored key is still current; the rest are dropped
    # (stale) or recomputed now
    sampled = {lev for lev, *_ in SAMPLES}
    current = {lev for lev in {k[0] for k in old.TABLE}
               if old.KEYS.get(lev) == T.table_key(lev)}
    rows = {k: tuple(np.array(a, dtype=float) for a in v) for k, v in old.TABLE.items()
            if (k[0] in sampled or k[0] in current)
            and not (k[0] in redo and (only is None or k == only))}
    t0 = time.time()
    for key in T._entries():
        if key[0] not in redo or (only is not None and key != only):
            continue
        nodes = np.array([[T._compute(*key, e, x) for x in X] for e in E])
        emid = T._edge_errors(nodes, np.array([[T._compute(*key, e, x) for x in X]
                                               for e in Em]), 0)
        xmid = T._edge_errors(nodes, np.array([[T._compute(*key, e, x) for x in Xm]
                                               for e in E]), 1)
        rows[key] = (nodes, emid, xmid)
        print(f"{key}: {time.time() - t0:.0f} s", flush=True)

    T.write_table(rows)
    print(f"wrote {T.TABLE_FILE} ({len(rows)} entries) in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
