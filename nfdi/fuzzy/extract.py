"""Automatic sector-nonlinearity extraction for any serial arm (docs/src/theory.md §1–§2).

    model = extract_sector_model(robot, delta=0.02)            # premises="auto"

1. sample N states in the box (scrambled Halton, seeded);
2. per group — upper-triangle entries of D(q), entries of C(q, q̇), entries of g(q) — drop the
   constant entries, scale each centred column by its standard deviation and pick a minimal
   set of premise entries by column-pivoted QR (rank by a relative tolerance); every other
   entry is an affine combination of them (least squares; the residual is reported);
3. bound the premises over the box (:mod:`nfdi.fuzzy.bounds`): D and g premises by the sampled
   range, C premises (linear in q̇) exactly per sampled q over the velocity box,
   Σ_k max(C_ab(q, e_k) v_k^lo, C_ab(q, e_k) v_k^hi); extremes polished by a local search
   over q, then widened on both sides by a margin;
4. build the rule base (product or additive) with consequents M = D/δ, A = [0, M − C], b = −g;
5. certify it on held-out states against Pinocchio.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from nfdi._checks import positive_period
from nfdi.budget import check_memory
from nfdi.errors import ConfigError, ExtractionError, ShapeError
from nfdi.fuzzy.bounds import min_inertia_eigenvalue, premise_bounds
from nfdi.fuzzy.box import StateBox
from nfdi.fuzzy.certificate import compute_certificate
from nfdi.fuzzy.fitting import (
    GROUPS,
    affine_from_groups,
    fit_affine,
    fit_entry_group,
    group_columns,
    group_matrices,
    group_scales,
    select_entries,
)
from nfdi.fuzzy.model import SectorModel
from nfdi.fuzzy.premises import (
    CallablePremises,
    EntryPremises,
    PaperPremises,
    PremiseSet,
    entry_name,
    parse_entry,
)
from nfdi.fuzzy.rules import MAX_PRODUCT_RULES, RuleBase, check_structure

if TYPE_CHECKING:  # annotations only
    from nfdi.robot import Robot

__all__ = [
    "EXTRACTION_VERSION",
    "MAX_AUTO_PRODUCT_PREMISES",
    "extract_sector_model",
    "extraction_bytes",
    "fit_affine",
    "select_entries",
]

#: structure="auto" picks the product rule base while p ≤ this, the additive one beyond.
MAX_AUTO_PRODUCT_PREMISES = 10
#: Version of the extraction: raised whenever the same settings give a different model
#: (2: round-off floors tied to the arm's scale, one-rule models of constant arms). Saved in
#: ``model.settings["extraction_version"]`` and part of ArmSetup's model-cache key, so a
#: cache never hands back a model that older code extracted.
EXTRACTION_VERSION = 2


def _resolve_premises(robot: Any, premises: Any, n: int) -> PremiseSet | str:
    if isinstance(premises, str):
        if premises in ("auto", "paper"):
            return premises
        raise ConfigError(f"premises must be 'auto', 'paper' or a list, got {premises!r}")
    if isinstance(premises, PremiseSet):
        if premises.n != n:
            raise ConfigError(f"premise set is for {premises.n} joints, robot has {n}")
        return premises
    if isinstance(premises, Sequence) and premises:
        items = list(premises)
        if all(isinstance(p, str) for p in items):
            return EntryPremises(robot, [parse_entry(p, n) for p in items])
        if all(callable(p) for p in items):
            return CallablePremises(items, n)
        if all(isinstance(p, tuple) and len(p) == 2 and isinstance(p[0], str)
               and callable(p[1]) for p in items):
            return CallablePremises([f for _, f in items], n, names=[nm for nm, _ in items])
    raise ConfigError(
        "premises must be 'auto', 'paper', a list of entry names ('D[0,1]', 'C[1,0]', "
        "'g[1]'), a list of callables x -> float, or a list of (name, callable) pairs; "
        f"got {premises!r}"
    )


def extraction_bytes(n: int, samples: int) -> int:
    """Memory (bytes) an extraction of an n-joint arm on ``samples`` states needs.

    The sample arrays (x, D, C, g, the grouped entries, the premise values, the per-sample
    velocity extremes of the C premises and the least-squares copies; the Coriolis basis is
    streamed, never kept for all samples): 8 · N · (18n² + 8n + 16), an upper envelope of the
    peak traced memory of two-link, UR5, Panda and chain 8–16 extractions (43 to 2112 floats
    per sample).
    """
    return 8 * int(samples) * (18 * n**2 + 8 * n + 16)


def extract_sector_model(
    robot: Robot,
    box: StateBox | None = None,
    *,
    delta: float,
    samples: int = 4096,
    seed: int = 0,
    structure: str = "auto",
    premises: str | Sequence[str | Callable[[np.ndarray], float]] | PremiseSet = "auto",
    rank_tol: float = 1e-9,
    constant_tol: float = 1e-12,
    margin: float = 0.05,
    polish: bool = True,
    fit_tol: float = 1e-9,
    max_rules: int = MAX_PRODUCT_RULES,
    certify: bool = True,
    certificate_states: int = 1000,
    progress: bool | None = None,
) -> SectorModel:
    """Build an exact T-S sector model of ``robot`` over ``box`` (docs/src/theory.md §1–§2).

    Args:
        robot: the nominal ``nfdi.Robot``.
        box: the state box; default ``StateBox.from_robot(robot)`` (URDF limits).
        delta: control period δ (s); the consequents are M = D/δ, A = [0, M − C], b = −g.
        samples: number of sample states N.
        seed: seed of the samples (and of everything random in the extraction).
        structure: ``"product"`` (2^p rules), ``"additive"`` (2p rules) or ``"auto"``
            (product while p ≤ 10).
        premises: ``"auto"`` (entries chosen by QR), ``"paper"`` (z1..z5 of §8, two-link
            arms), entry names (``["D[0,1]", "C[1,0]", ...]``), callables x -> float, or
            (name, callable) pairs. Hand-given premises get least-squares affine maps.
        rank_tol: relative rank tolerance of the pivoted QR.
        constant_tol: an entry with std ≤ constant_tol · max(group's max |entry|, the
            group's scale on this arm, :func:`nfdi.fuzzy.fitting.group_scales`) is constant
            (so an entry ≡ 0 computed with round-off is constant too). An arm with no
            varying entry gets no premise: one rule, the linear model.
        margin: the premise bounds are widened on both sides by margin × range.
        polish: refine the sampled premise extremes by a bounded local search over q
            (:func:`nfdi.fuzzy.bounds.premise_bounds`).
        fit_tol: largest allowed affine-fit residual (max |error| / group's max |entry|).
        max_rules: largest product rule base accepted when asked for explicitly.
        certify: compute the exactness certificate (on held-out states).
        certificate_states: uniform states, and again velocity-corner states, to certify on.
        progress: a tqdm bar over the bounds step (the long one); ``None`` shows it when
            stderr is a terminal, after 2 s.

    Returns:
        The :class:`SectorModel`.

    Raises:
        ConfigError: bad δ, sample count, structure, premises, a product base too large, or
            sample arrays past the memory budget (:mod:`nfdi.budget`).
        MissingLimitError: default box and a joint without velocity limit.
        ExtractionError: the premises do not span the model (fit residual above fit_tol), or
            (premises ``"auto"``) too few samples for the number of premises: the message
            says how many are needed.

    Examples:
        The shipped two-link arm gives the paper's p = 5 premises and 32 product rules
        (theory.md §2, §8), certified against Pinocchio on held-out states:

        >>> from nfdi import Robot
        >>> from nfdi.fuzzy import extract_sector_model
        >>> model = extract_sector_model(Robot.two_link(), delta=0.02, samples=512)
        >>> model.n_premises, model.n_rules, model.structure
        (5, 32, 'product')
        >>> model.certificate.passed, model.certificate.exactness < 1e-12
        (True, True)
    """
    t_start = time.perf_counter()
    from nfdi.robot import Robot

    if not isinstance(robot, Robot):
        raise ConfigError(f"robot must be an nfdi.Robot (e.g. Robot.two_link(), "
                          f"Robot.from_urdf(path)), got {type(robot).__name__}")
    n = int(robot.n)
    positive_period(delta)
    if not (isinstance(samples, int | np.integer) and samples >= 32):
        raise ConfigError(f"samples must be an integer ≥ 32, got {samples!r}")
    if structure not in ("auto", "product", "additive"):
        raise ConfigError(f"structure must be 'auto', 'product' or 'additive', got {structure!r}")
    for name, value in (("rank_tol", rank_tol), ("fit_tol", fit_tol), ("margin", margin),
                        ("constant_tol", constant_tol)):
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"{name} must be a finite number ≥ 0, got {value!r}")
    if box is None:
        box = StateBox.from_robot(robot)
    elif not isinstance(box, StateBox):
        raise ConfigError(f"box must be a StateBox or None, got {type(box).__name__}")
    if box.n != n:
        raise ShapeError(f"state box has {box.n} joints, robot '{robot.name}' has {n}")
    chosen = _resolve_premises(robot, premises, n)
    check_memory(f"an extraction with samples = {samples} of the {n}-joint '{robot.name}'",
                 extraction_bytes(n, samples),
                 "use fewer samples (the default 4096 certifies the shipped and "
                 "example arms)")
    timing: dict[str, float] = {}

    t = time.perf_counter()
    X = box.sample(int(samples), seed=seed)
    D, C, g = robot.sample_terms(X)
    timing["terms"] = time.perf_counter() - t

    t = time.perf_counter()
    columns = group_columns(n)
    Y = group_matrices(D, C, g)
    v_max = float(np.max(np.abs(np.concatenate([box.v_lower, box.v_upper]))))
    scales = group_scales(robot, D, v_max)  # what round-off is judged against, per group
    group_stats: dict[str, dict[str, Any]] = {}
    if chosen == "auto":
        entries: list[tuple[str, int, int]] = []
        picks = {}
        for grp in GROUPS:
            idx, constant = select_entries(Y[grp], rank_tol=rank_tol, constant_tol=constant_tol,
                                           scale=scales[grp])
            _check_sample_count(robot.name, grp, idx.size, int((~constant).sum()), int(samples))
            picks[grp] = (idx, constant)
            entries += [(grp, *columns[grp][i]) for i in idx]
        # no entry varies (D, C, g constant over the box): no premise, one rule — the linear model
        prem: PremiseSet = EntryPremises(robot, entries)
    elif chosen == "paper":
        prem = PaperPremises.fit(robot, seed=seed)
        picks = None
    else:
        prem = chosen
        picks = None
    if isinstance(prem, EntryPremises):
        Z = prem.from_terms(D, C, g)
    else:
        Z = prem.values_batch(X)
    if not np.all(np.isfinite(Z)):
        raise ExtractionError("premise values are not finite at some sample states")
    timing["select"] = time.perf_counter() - t

    # affine maps, per group, on that group's premises (or all, for user premises)
    t = time.perf_counter()
    p = prem.p
    groups = np.array(prem.groups)
    coef: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for grp in GROUPS:
        cols = np.flatnonzero((groups == grp) | (groups == "user"))
        Yg = Y[grp]
        scale = max(float(np.abs(Yg).max(initial=0.0)), scales[grp], np.finfo(float).tiny)
        if picks is not None:  # auto: premises are entries, constants are constants
            c, G, res = fit_entry_group(Z[:, cols], Yg, *picks[grp])
        else:
            c, G, res = fit_affine(Z[:, cols], Yg)
        Gfull = np.zeros((p, Yg.shape[1]))
        Gfull[cols] = G
        coef[grp] = (c, Gfull)
        rel = res / scale
        worst = int(np.argmax(rel)) if rel.size else 0
        group_stats[grp] = {
            "entries": int(Yg.shape[1]),
            "constant": int(picks[grp][1].sum()) if picks is not None else None,
            "premises": int(cols.size),
            "residual": float(rel.max(initial=0.0)),
        }
        if rel.size and rel[worst] > fit_tol:
            a, b = columns[grp][worst]
            what = ("the automatically chosen premises" if picks is not None
                    else "the given premises do not span the model:")
            raise ExtractionError(
                f"robot '{robot.name}': {what} entry {entry_name(grp, a, b)} is not affine in "
                f"them (relative residual {rel[worst]:.2e} > fit_tol {fit_tol:.1e})"
                + ("; lower rank_tol" if picks is not None else
                   "; add premises or use premises='auto'")
            )
    affine = affine_from_groups(coef, n, p)
    timing["fit"] = time.perf_counter() - t

    if structure == "auto":
        structure = "product" if p <= MAX_AUTO_PRODUCT_PREMISES else "additive"
    check_structure(structure, p, max_rules)

    t = time.perf_counter()
    bar = _progress_bar(prem.p, f"extract {robot.name}: premise bounds", progress)
    try:
        lower, upper, bound_info = premise_bounds(
            prem, X, Z, box, margin=margin, seed=seed, polish=polish,
            floor=_range_floors(prem, scales, constant_tol),
            on_premise=None if bar is None else bar.update)
    finally:
        if bar is not None:
            bar.close()
    timing["bounds"] = time.perf_counter() - t

    t = time.perf_counter()
    rules = RuleBase.from_affine(prem, lower, upper, structure, affine, float(delta),
                                 meta={"kind": "exact"})
    lam_min = np.linalg.eigvalsh(D)[:, 0]
    if np.any(lam_min <= 0):
        raise ExtractionError(f"robot '{robot.name}': D(q) is not positive definite at some "
                              "sample states")
    alpha_M = float(delta / min_inertia_eigenvalue(robot, box, lam_min, X[:, :n],
                                                   polish=polish))  # α_M = max ‖M⁻¹‖
    alpha_joints = float(delta) * np.linalg.inv(D).diagonal(axis1=1, axis2=2).max(axis=0)
    timing["rules"] = time.perf_counter() - t

    settings = {
        "samples": int(samples), "seed": int(seed), "rank_tol": float(rank_tol),
        "constant_tol": float(constant_tol), "margin": float(margin), "polish": bool(polish),
        "fit_tol": float(fit_tol),
        "premises": premises if isinstance(premises, str) else "given",
        "certificate_states": int(certificate_states),
        "extraction_version": EXTRACTION_VERSION,
    }
    model = SectorModel(robot=robot, box=box, delta=float(delta), premises=prem, rules=rules,
                        affine=affine, structure=structure, alpha_M_estimate=alpha_M,
                        alpha_M_joints=alpha_joints,
                        settings=settings, info={"groups": group_stats, "bounds": bound_info})
    timing["extraction"] = time.perf_counter() - t_start
    if certify:
        t = time.perf_counter()
        model.certificate = compute_certificate(model, n_uniform=certificate_states,
                                                n_corners=certificate_states,
                                                seed=seed + 1_000_003)
        timing["certificate"] = time.perf_counter() - t
    model.info["timing"] = timing
    model.info["extraction_seconds"] = timing["extraction"]
    return model


def _range_floors(prem: PremiseSet, scales: dict[str, float], constant_tol: float
                  ) -> np.ndarray:
    """(p,) the smallest range of a varying premise: constant_tol × its group's scale for
    entries of D, C, g (a narrower one is round-off of a constant entry); 0 for others."""
    if not isinstance(prem, EntryPremises):
        return np.zeros(prem.p)
    return np.array([constant_tol * scales[grp] for grp in prem.groups], dtype=float)


def _check_sample_count(robot: str, group: str, rank: int, varying: int, samples: int) -> None:
    """ExtractionError when the samples, not the robot, limit a group's premise count.

    N samples span at most N − 1 centred directions: a rank of N − 1 (with more varying
    entries than that) says the QR ran out of samples, and the model it would give is not
    exact off the samples. Needed: more samples than the group's varying entries.
    """
    if rank < samples - 1 or varying <= rank:
        return
    needed = varying + 2
    raise ExtractionError(
        f"robot '{robot}': samples={samples} is too few: the {varying} varying entries of "
        f"{group} reached rank {rank} = samples − 1, so the samples, not the robot, set the "
        f"premise count and the model would not be exact; use samples ≥ {needed} (more than "
        f"the {varying} varying entries of {group}), e.g. samples={max(2 * needed, 4096)}"
    )


def _progress_bar(total: int, desc: str, enabled: bool | None) -> Any:
    """A tqdm bar (shown after 2 s), or None."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="premise", delay=2.0, mininterval=0.5,
                file=sys.stderr, leave=False)
