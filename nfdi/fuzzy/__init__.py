"""Sector-nonlinearity extraction and Takagi–Sugeno rule bases (docs/src/theory.md §1–§2).

    from nfdi import Robot
    from nfdi.fuzzy import extract_sector_model
    model = extract_sector_model(Robot.two_link(), delta=0.02)   # p = 5, 32 rules
    print(model)
    priors = model.rule_priors(fraction=0.5, seed=0)

The model and its priors are what :class:`~nfdi.control.DNFController` is built from.
"""

from __future__ import annotations

from nfdi.fuzzy.box import StateBox
from nfdi.fuzzy.certificate import Certificate, compute_certificate
from nfdi.fuzzy.extract import extract_sector_model
from nfdi.fuzzy.io import load_model, save_model
from nfdi.fuzzy.model import AffineMaps, SectorModel
from nfdi.fuzzy.premises import CallablePremises, EntryPremises, PaperPremises, PremiseSet
from nfdi.fuzzy.priors import indefinite_fraction, physical_priors, rule_priors
from nfdi.fuzzy.rules import RuleBase

__all__ = [
    "AffineMaps",
    "CallablePremises",
    "Certificate",
    "EntryPremises",
    "PaperPremises",
    "PremiseSet",
    "RuleBase",
    "SectorModel",
    "StateBox",
    "compute_certificate",
    "extract_sector_model",
    "indefinite_fraction",
    "load_model",
    "physical_priors",
    "rule_priors",
    "save_model",
]
