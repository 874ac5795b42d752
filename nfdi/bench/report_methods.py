"""The methods section of the suite's report.html: the scenarios in physical units
(:func:`nfdi.bench.stresses.scenario_table_markdown`), the gain rule, the tuning budget and
what an oracle knows — written from the constants the suite runs with."""

from __future__ import annotations

__all__ = ["methods_markdown"]


def methods_markdown() -> str:
    """The report's "Methods" section (Markdown: headings, paragraphs, one table)."""
    from nfdi.bench import tuning
    from nfdi.bench.leaderboard import ORACLES
    from nfdi.bench.runs import SETTLE
    from nfdi.bench.stresses import scenario_table_markdown
    from nfdi.study import gain_rule

    scales = ", ".join(f"{s:g}" for s in tuning.CANDIDATES)
    return "\n".join([
        "## Methods\n",
        "### Scenarios\n",
        scenario_table_markdown() + "\n",
        "### Gain rule\n",
        "Every controller's gains follow from the nominal model only (`nfdi.study.gain_rule`): "
        "a base bandwidth per joint ω_l(δ) = min(1/(5δ), √(max(τ_max,l − ḡ_l, 0.1 τ_max,l) / "
        f"(m_l · {gain_rule.E_REF:g} rad))), ḡ_l the largest gravity torque along the "
        "reference, m_l the inertia the family's torque is spent on (the row norm of D̂ for "
        "computed torque, discrete computed torque and the DNF; the apparent inertia "
        "1/(D̂(q_c)⁻¹)_ll for PD+g, Slotine–Li and the DNN); each controller's gains from "
        f"s_c ω (ζ = {gain_rule.ZETA:g}). The paper's two-link arm keeps its hand-tuned "
        "gains (those of `nfdi reproduce`).\n",
        "### Tuning budget\n",
        f"One scale s_c per (arm, controller), the same 1-D search for every controller: "
        f"{len(tuning.CANDIDATES)} candidates ({scales}), a {tuning.TUNING_DURATION:g}-s "
        f"tuning reference and {len(tuning.TUNING_SEEDS)} prior seeds "
        f"({', '.join(map(str, tuning.TUNING_SEEDS))}) that the test scenarios do not use; a "
        f"candidate that diverges from the raw 0.1-rad start (a {tuning.RAW_START_DURATION:g}-s "
        "run) is not admissible (`nfdi bench --retune`). At other δ the rule re-derives the "
        "gains from that scale.\n",
        "### What an oracle knows\n",
        f"*Oracle* ({', '.join(sorted(ORACLES))}, and their variants): the plant's exact "
        "rigid-body model at t = 0 — not the payload added at T/2, nor the friction, "
        "armature and damping of the friction and mujoco scenarios, which no controller "
        "knows. Every other controller sees its nominal or perturbed model and its priors.\n",
        "### Score and figures\n",
        f"Score: the mean over joints of the RMS tracking error after the first {SETTLE:g} s "
        "(rad). The figures beside it and the *tracks* conditions are stated above the "
        "rankings.\n",
    ])
