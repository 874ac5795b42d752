"""Where the DNF loses, said from the data: the paragraph the leaderboard and report.html put
before the W/T/L tables (:func:`nfdi.bench.leaderboard.wtl_outcomes`)."""

from __future__ import annotations

from collections.abc import Sequence

from nfdi.bench.leaderboard import (
    MARKS,
    Cell,
    _ordered_arms,
    _rank_key,
    is_oracle,
    wtl_outcomes,
)

__all__ = ["best_rival_markdown", "losses_markdown", "losses_section"]


def losses_markdown(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """Per scenario, a bullet naming each arm where the DNF loses and to which baselines
    (oracles marked), the non-oracle losses counted, and the cells where both failed."""
    table = wtl_outcomes(cells, defaults)
    lines, total, honest = [], 0, 0
    for scen, rows in table.items():
        lost: dict[str, list[str]] = {}
        failed: dict[str, list[str]] = {}
        for name, row in rows.items():
            for arm, (res, _dnf, _rival) in row.items():
                if res == "loss":
                    lost.setdefault(arm, []).append(name)
                elif res == "both failed":
                    failed.setdefault(arm, []).append(name)
        n_lost = sum(len(v) for v in lost.values())
        n_plain = sum(not _all_oracles(rows[n]) for v in lost.values() for n in v)
        total, honest = total + n_lost, honest + n_plain
        if not lost and not failed:
            lines.append(f"- **{scen}**: no loss.")
            continue
        parts = [f"on **{arm}** to {', '.join(lost[arm])}" for arm in _ordered_arms(set(lost))]
        text = f"- **{scen}**: {n_lost} losses ({n_plain} to non-oracles)"
        text += (": " + "; ".join(parts)) if parts else ""
        if failed:
            text += ". Both failed: " + "; ".join(
                f"{arm} with {len(failed[arm])} baseline{'s' if len(failed[arm]) > 1 else ''}"
                for arm in _ordered_arms(set(failed)))
        lines.append(text + ".")
    head = (f"Over every scenario the DNF loses {total} arm × baseline comparisons, {honest} "
            "of them to a baseline that does not know the plant's model (W/T/L tables below; "
            "a loss is the DNF's interval entirely above the baseline's, or the DNF failing "
            "where the baseline did not).\n")
    return head + "\n" + "\n".join(lines) + "\n"


def _all_oracles(row: dict[str, tuple[str, Cell, Cell]]) -> bool:
    """Whether a W/T/L row's baseline is an oracle (its cells' controllers, by registry name;
    a family's rows are all oracles or none: :func:`nfdi.bench.leaderboard.is_oracle`)."""
    return all(is_oracle(rival.controller) for _res, _dnf, rival in row.values())


def best_rival_markdown(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """Per scenario, one row per arm: the best-ranked baseline that is not an oracle, its
    score and the DNF's (with intervals), and the DNF's mark against it."""
    out = []
    for scen, rows in wtl_outcomes(cells, defaults).items():
        best: dict[str, tuple[str, Cell, Cell]] = {}
        for row in rows.values():
            if _all_oracles(row):
                continue
            for arm, (res, dnf, rival) in row.items():
                if arm not in best or _rank_key(rival) < _rank_key(best[arm][2]):
                    best[arm] = (res, dnf, rival)
        if not best:
            continue
        out.append(f"**{scen}**\n")
        out.append("| arm | best non-oracle baseline | its score [rad] | DNF's score [rad] | DNF |")
        out.append("|---|---|---|---|:-:|")
        for arm in _ordered_arms(set(best)):
            res, dnf, rival = best[arm]
            out.append(f"| {arm} | {rival.label()} | {rival.score_text()} | "
                       f"{dnf.score_text()} | {MARKS[res]} |")
        out.append("")
    return "\n".join(out)


def losses_section(cells: Sequence[Cell], defaults: dict[str, float]) -> str:
    """The leaderboard's "Where the DNF loses" text: the paragraph, then the best non-oracle
    baseline per arm (:func:`nfdi.bench.leaderboard.leaderboard_markdown`'s ``losses``)."""
    return "\n".join([losses_markdown(cells, defaults),
                      "The best baseline that does not know the plant's model, per arm, "
                      "against the DNF (each side the better of its family's rows):\n",
                      best_rival_markdown(cells, defaults)])
