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
        f"s_c ω (ζ = {gain_rule.ZETA:g}) and a second knob per family. On two_link every row "
        "takes the rule's tuned gains, beside a *dnf (hand)* row (registry name `dnf-hand`) "
        "with the paper's hand-tuned gains (those of `nfdi reproduce`): ranked, not counted as "
        "a baseline in the DNF's W/T/L.\n",
        "### Tuning budget\n",
        f"The same search for every controller (`nfdi bench --retune`): "
        f"{len(tuning.CANDIDATES)} scales s_c ({scales}) × "
        f"{len(next(iter(tuning.SECOND_VALUES.values())))} values of the family's second "
        f"knob, each scored on a {tuning.TUNING_DURATION:g}-s tuning reference on a stressed "
        f"plant with the prior seeds {', '.join(map(str, tuning.SCORE_SEEDS))}; a candidate "
        "that diverges from the raw 0.1-rad start on any of the prior seeds "
        f"{', '.join(map(str, tuning.TUNING_SEEDS))} (a {tuning.RAW_START_DURATION:g}-s run) "
        "is not admissible. None of these seeds is a test seed. At other δ the rule "
        "re-derives the gains from the tuned values.\n",
        "### What an oracle knows\n",
        f"*Oracle* ({', '.join(sorted(ORACLES))}, and their variants): the plant's exact "
        "rigid-body model at t = 0 (pd-g: its exact gravity) — not the payload added at T/2, "
        "nor the friction, "
        "armature and damping of the friction and mujoco scenarios, which no controller "
        "knows. Every other controller sees its nominal or perturbed model and its priors.\n",
        "### Score and figures\n",
        f"Score: the mean over joints of the RMS tracking error after the first {SETTLE:g} s "
        "(rad). The figures beside it and the *tracks* conditions are stated above the "
        "rankings.\n",
    ])
