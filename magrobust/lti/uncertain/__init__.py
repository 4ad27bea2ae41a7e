"""Uncertain models: ureal, ucomplex, ultidyn, UncertainSystem arithmetic, connect, lftdata.

Modules: :mod:`blocks` (element descriptors and normalization), :mod:`elements` (the element
constructors), :mod:`system` (the LFT representation, ``+ - * /``, feedback, series, parallel),
:mod:`connect` (named signals), :mod:`sampling` (usubs, usample), :mod:`lftdata` (M and the
Δ blocks, minimal repetitions), :mod:`parse` (transfer-function text with parameters).
"""

from magrobust.lti.uncertain.blocks import UComplex, ULTIDyn, UReal
from magrobust.lti.uncertain.connect import NamedSystem, connect, named
from magrobust.lti.uncertain.elements import ucomplex, ultidyn, ureal
from magrobust.lti.uncertain.lftdata import LftData, lftdata
from magrobust.lti.uncertain.parse import parse_utf
from magrobust.lti.uncertain.sampling import UncertainSamples, usample, usubs
from magrobust.lti.uncertain.system import UncertainSystem, feedback, inverse, parallel, series

__all__ = [
    "LftData",
    "NamedSystem",
    "UComplex",
    "ULTIDyn",
    "UReal",
    "UncertainSamples",
    "UncertainSystem",
    "connect",
    "feedback",
    "inverse",
    "lftdata",
    "named",
    "parallel",
    "parse_utf",
    "series",
    "ucomplex",
    "ultidyn",
    "ureal",
    "usample",
    "usubs",
]
