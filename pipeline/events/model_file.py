"""Event-model files (YAML): hypotheses, priors, evidence and conditional distributions.

A model file declares the evidence variables, the hypotheses with their priors and,
per hypothesis, one conditional distribution P(E_k | H) for every evidence
variable. Two kinds:

* ``kind: competing`` — two or more mutually exclusive hypotheses whose priors sum
  to 1; inference by Eq. 3.
* ``kind: single`` — exactly one hypothesis H, inference against ¬H by Eq. 4. The
  optional ``negation`` block names ¬H and may give P(E_k | ¬H); evidence it leaves
  out gets the paper's default ``{distribution: constant, p: 0.5}``.

Example (``kind: single``)::

    name: drop_off
    kind: single
    evidence:
      E3: {description: person-luggage distance now, units: m}
    hypotheses:
      - name: drop_off
        prior: 0.5
        evidence:
          E3: {distribution: threshold, threshold: 1.5, p_above: 0.01}
    negation:
      name: not_drop_off

Distribution blocks carry a ``distribution`` tag (constant, threshold, histogram,
uniform, gaussian, rayleigh, maxwell) plus that family's parameters, named as in
:mod:`pipeline.events.distributions`. Unknown fields are rejected everywhere.

Every loading problem raises :class:`EventModelError`, whose message has one line
per problem: ``<file>: <field path>: <problem>``, e.g.
``zone.yaml: hypotheses[1].evidence.E2.sigma: Input should be greater than 0``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

import numpy as np
import yaml
from numpy.typing import ArrayLike
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pipeline.events.bayes import ZeroDenominator, posterior_competing, posterior_single
from pipeline.events.distributions import DISTRIBUTIONS, Constant, Distribution

#: a pydantic document model validated by :func:`validate_document`
M = TypeVar("M", bound=BaseModel)

__all__ = [
    "EventModel",
    "EventModelError",
    "EventModelSpec",
    "dump_event_model",
    "fit_model",
    "load_event_model",
    "parse_event_model",
]

Kind = Literal["competing", "single"]

# ---------------------------------------------------------------------------
# File schema (pydantic)
# ---------------------------------------------------------------------------

Finite = Annotated[float, Field(allow_inf_nan=False)]
Probability = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)]
PositiveFinite = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ConstantSpec(_Strict):
    distribution: Literal["constant"]
    p: Probability = 0.5


class ThresholdSpec(_Strict):
    distribution: Literal["threshold"]
    threshold: Finite
    p_above: Probability


class HistogramSpec(_Strict):
    distribution: Literal["histogram"]
    edges: Annotated[list[Finite], Field(min_length=2)]
    probs: list[Probability]

    @model_validator(mode="after")
    def _check(self) -> HistogramSpec:
        if any(b <= a for a, b in zip(self.edges, self.edges[1:], strict=False)):
            raise ValueError("edges must be strictly increasing")
        if len(self.probs) != len(self.edges) - 1:
            raise ValueError(
                f"probs needs len(edges) - 1 = {len(self.edges) - 1} values, got {len(self.probs)}"
            )
        if sum(self.probs) > 1.0 + 1e-9:
            raise ValueError(f"probs must sum to at most 1, got {sum(self.probs):.6g}")
        return self


class UniformSpec(_Strict):
    distribution: Literal["uniform"]
    low: Finite
    high: Finite

    @model_validator(mode="after")
    def _check(self) -> UniformSpec:
        if not self.low < self.high:
            raise ValueError(f"low ({self.low}) must be less than high ({self.high})")
        return self


class GaussianSpec(_Strict):
    distribution: Literal["gaussian"]
    mu: Finite
    sigma: PositiveFinite


class RayleighSpec(_Strict):
    distribution: Literal["rayleigh"]
    sigma: PositiveFinite


class MaxwellSpec(_Strict):
    distribution: Literal["maxwell"]
    a: PositiveFinite


DistributionSpec = Annotated[
    ConstantSpec
    | ThresholdSpec
    | HistogramSpec
    | UniformSpec
    | GaussianSpec
    | RayleighSpec
    | MaxwellSpec,
    Field(discriminator="distribution"),
]


class EvidenceSpec(_Strict):
    """Declaration of one evidence variable. ``description`` and ``units`` document it;
    in an event-type file (:mod:`pipeline.events.event_types`) ``feature`` names the
    quantity the engine measures for it and ``lag_s`` how long ago (s)."""

    description: str = ""
    units: str = ""
    feature: Annotated[str, Field(min_length=1)] | None = None
    lag_s: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 0.0


class HypothesisSpec(_Strict):
    name: Annotated[str, Field(min_length=1)]
    prior: Probability
    description: str = ""
    evidence: dict[str, DistributionSpec]


class NegationSpec(_Strict):
    name: Annotated[str, Field(min_length=1)] | None = None
    evidence: dict[str, DistributionSpec] = Field(default_factory=dict)


class EventModelSpec(_Strict):
    """Top level of an event-model file."""

    name: Annotated[str, Field(min_length=1)]
    description: str = ""
    kind: Kind
    evidence: Annotated[dict[str, EvidenceSpec | None], Field(min_length=1)]
    hypotheses: Annotated[list[HypothesisSpec], Field(min_length=1)]
    negation: NegationSpec | None = None


_TAGS = frozenset(DISTRIBUTIONS)


class EventModelError(ValueError):
    """An event-model file (or dict) is malformed.

    ``source`` is the file name, ``problems`` a list of (field path, message).
    """

    def __init__(self, source: str, problems: list[tuple[str, str]]) -> None:
        self.source = source
        self.problems = problems
        super().__init__("\n".join(f"{source}: {path}: {msg}" for path, msg in problems))


def _format_loc(loc: tuple[int | str, ...]) -> str:
    """('hypotheses', 1, 'evidence', 'E2', 'gaussian', 'sigma') → hypotheses[1].evidence.E2.sigma.

    The discriminator tag pydantic inserts after an evidence key is dropped.
    """
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
            continue
        if i >= 2 and loc[i - 2] == "evidence" and part in _TAGS:
            continue  # the union-member tag pydantic inserts after the evidence key
        out += f".{part}" if out else str(part)
    return out or "<root>"


def _clean_msg(msg: str) -> str:
    return msg.removeprefix("Value error, ")


def _semantic_problems(spec: EventModelSpec) -> list[tuple[str, str]]:
    problems: list[tuple[str, str]] = []
    declared = list(spec.evidence)
    declared_txt = ", ".join(declared)
    n_h = len(spec.hypotheses)
    if spec.kind == "competing":
        if n_h < 2:
            problems.append(
                ("hypotheses", f"a 'competing' model needs at least 2 hypotheses, got {n_h}")
            )
        if spec.negation is not None:
            problems.append(("negation", "only allowed when kind is 'single'"))
        total = sum(h.prior for h in spec.hypotheses)
        if not math.isclose(total, 1.0, abs_tol=1e-6):
            problems.append(("hypotheses", f"priors must sum to 1, got {total:.6g}"))
    elif n_h != 1:
        problems.append(("hypotheses", f"a 'single' model needs exactly 1 hypothesis, got {n_h}"))

    seen: dict[str, int] = {}
    for i, hyp in enumerate(spec.hypotheses):
        if hyp.name in seen:
            problems.append(
                (
                    f"hypotheses[{i}].name",
                    f"duplicate hypothesis name {hyp.name!r} (also hypotheses[{seen[hyp.name]}])",
                )
            )
        seen.setdefault(hyp.name, i)
        for ev in hyp.evidence:
            if ev not in spec.evidence:
                problems.append(
                    (
                        f"hypotheses[{i}].evidence.{ev}",
                        f"evidence {ev!r} is not declared in 'evidence' (declared: {declared_txt})",
                    )
                )
        for ev in declared:
            if ev not in hyp.evidence:
                problems.append(
                    (
                        f"hypotheses[{i}].evidence",
                        f"missing conditional distribution for evidence {ev!r}",
                    )
                )
    if spec.negation is not None:
        for ev in spec.negation.evidence:
            if ev not in spec.evidence:
                problems.append(
                    (
                        f"negation.evidence.{ev}",
                        f"evidence {ev!r} is not declared in 'evidence' (declared: {declared_txt})",
                    )
                )
        if spec.negation.name is not None and spec.negation.name in seen:
            problems.append(
                ("negation.name", f"{spec.negation.name!r} is already a hypothesis name")
            )
    return problems


def _to_distribution(spec: BaseModel) -> Distribution:
    data = spec.model_dump()
    cls = DISTRIBUTIONS[data.pop("distribution")]
    return cls(**data)


# ---------------------------------------------------------------------------
# Runtime model
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class EventModel:
    """A validated event model ready for inference.

    ``hypotheses`` lists all hypotheses in order, for ``kind == "single"`` the
    hypothesis followed by its negation; ``priors`` matches (for ``single``:
    (P(H), 1 − P(H))). ``conditionals[h][e]`` is P(e | h) for every hypothesis h
    (including the negation) and every evidence name e in ``evidence``.
    """

    name: str
    kind: Kind
    evidence: tuple[str, ...]
    hypotheses: tuple[str, ...]
    priors: tuple[float, ...]
    conditionals: Mapping[str, Mapping[str, Distribution]]
    description: str = ""
    evidence_info: Mapping[str, Mapping[str, str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.priors) != len(self.hypotheses):
            raise ValueError("priors and hypotheses differ in length")
        for h in self.hypotheses:
            missing = [e for e in self.evidence if e not in self.conditionals.get(h, {})]
            if missing:
                raise ValueError(f"hypothesis {h!r} has no conditional for {missing}")
        if self.kind == "single" and len(self.hypotheses) != 2:
            raise ValueError("a 'single' model holds exactly H and ¬H")

    # -- construction -------------------------------------------------------

    @classmethod
    def single(
        cls,
        name: str,
        conditionals: Mapping[str, Distribution],
        *,
        prior: float = 0.5,
        negation: Mapping[str, Distribution] | None = None,
        negation_name: str | None = None,
        description: str = "",
    ) -> EventModel:
        """H versus ¬H (Eq. 4); evidence missing from ``negation`` gets Constant(0.5)."""
        negation = dict(negation or {})
        not_name = negation_name or f"not_{name}"
        neg = {e: negation.get(e, Constant(0.5)) for e in conditionals}
        extra = set(negation) - set(conditionals)
        if extra:
            raise ValueError(f"negation gives conditionals for unknown evidence {sorted(extra)}")
        if not 0.0 <= prior <= 1.0:
            raise ValueError(f"prior must be in [0, 1], got {prior!r}")
        return cls(
            name=name,
            kind="single",
            evidence=tuple(conditionals),
            hypotheses=(name, not_name),
            priors=(float(prior), 1.0 - float(prior)),
            conditionals={name: dict(conditionals), not_name: neg},
            description=description,
        )

    # -- inference ------------------------------------------------------------

    def likelihoods(self, evidence: Mapping[str, ArrayLike]) -> np.ndarray:
        """Per-evidence likelihoods of shape (H, E, T).

        ``evidence`` maps every evidence name to a 1-D array of shape (T,) (or a
        scalar, broadcast) of evidence values; NaN marks missing evidence.
        """
        unknown = set(evidence) - set(self.evidence)
        if unknown:
            raise ValueError(f"model {self.name!r} has no evidence named {sorted(unknown)}")
        missing = [e for e in self.evidence if e not in evidence]
        if missing:
            raise ValueError(f"model {self.name!r} needs evidence {missing}")
        arrays = np.broadcast_arrays(
            *(np.atleast_1d(np.asarray(evidence[e], dtype=float)) for e in self.evidence)
        )
        if arrays[0].ndim != 1:
            raise ValueError("evidence arrays must be 1-D, shape (T,)")
        return np.stack(
            [
                np.stack(
                    [
                        self.conditionals[h][e].likelihood(x)
                        for e, x in zip(self.evidence, arrays, strict=True)
                    ]
                )
                for h in self.hypotheses
            ]
        )

    def posterior_array(
        self, evidence: Mapping[str, ArrayLike], *, zero_denominator: ZeroDenominator = "nan"
    ) -> np.ndarray:
        """Posteriors of shape (H, T), rows in the order of ``hypotheses``."""
        lik = self.likelihoods(evidence)
        if self.kind == "single":
            p = posterior_single(lik[0], lik[1], self.priors[0], zero_denominator=zero_denominator)
            return np.stack([p, 1.0 - p])
        return posterior_competing(lik, self.priors, zero_denominator=zero_denominator)

    def posterior(
        self, evidence: Mapping[str, ArrayLike], *, zero_denominator: ZeroDenominator = "nan"
    ) -> dict[str, np.ndarray]:
        """Posteriors by hypothesis name, each of shape (T,)."""
        post = self.posterior_array(evidence, zero_denominator=zero_denominator)
        return dict(zip(self.hypotheses, post, strict=True))

    # -- serialisation --------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The model in the file format (round-trips through :func:`parse_event_model`)."""

        def dist(d: Distribution) -> dict[str, Any]:
            return {"distribution": d.tag, **d.params()}

        hyps = self.hypotheses if self.kind == "competing" else self.hypotheses[:1]
        out: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "kind": self.kind,
            "evidence": {e: dict(self.evidence_info.get(e, {})) for e in self.evidence},
            "hypotheses": [
                {
                    "name": h,
                    "prior": p,
                    "evidence": {e: dist(self.conditionals[h][e]) for e in self.evidence},
                }
                for h, p in zip(hyps, self.priors, strict=False)
            ],
        }
        if self.kind == "single":
            not_h = self.hypotheses[1]
            out["negation"] = {
                "name": not_h,
                "evidence": {e: dist(self.conditionals[not_h][e]) for e in self.evidence},
            }
        return out


def _evidence_info(spec: EvidenceSpec | None) -> dict[str, Any]:
    """The declared fields of one evidence variable (``feature``/``lag_s`` only when set)."""
    if spec is None:
        return {}
    out = spec.model_dump(exclude_none=True)
    if out.get("lag_s") == 0.0:
        del out["lag_s"]
    return out


def validate_document(model: type[M], data: Any, source: str) -> M:
    """``data`` (an already-parsed YAML/JSON document) validated as ``model``; every problem
    becomes one ``(field path, message)`` of an :class:`EventModelError` naming ``source``."""
    if not isinstance(data, Mapping):
        raise EventModelError(
            source, [("<root>", f"expected a mapping at the top level, got {type(data).__name__}")]
        )
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise EventModelError(
            source, [(_format_loc(e["loc"]), _clean_msg(e["msg"])) for e in exc.errors()]
        ) from None


def parse_event_model(data: Any, source: str = "<dict>") -> EventModel:
    """Validate an already-parsed model document; ``source`` names it in errors."""
    spec = validate_document(EventModelSpec, data, source)
    problems = _semantic_problems(spec)
    if problems:
        raise EventModelError(source, problems)

    evidence = tuple(spec.evidence)
    info = {e: _evidence_info(v) for e, v in spec.evidence.items()}
    if spec.kind == "single":
        hyp = spec.hypotheses[0]
        neg = spec.negation or NegationSpec()
        not_name = neg.name or f"not_{hyp.name}"
        return EventModel(
            name=spec.name,
            kind="single",
            evidence=evidence,
            hypotheses=(hyp.name, not_name),
            priors=(hyp.prior, 1.0 - hyp.prior),
            conditionals={
                hyp.name: {e: _to_distribution(hyp.evidence[e]) for e in evidence},
                not_name: {
                    e: (_to_distribution(neg.evidence[e]) if e in neg.evidence else Constant(0.5))
                    for e in evidence
                },
            },
            description=spec.description,
            evidence_info=info,
        )
    return EventModel(
        name=spec.name,
        kind="competing",
        evidence=evidence,
        hypotheses=tuple(h.name for h in spec.hypotheses),
        priors=tuple(h.prior for h in spec.hypotheses),
        conditionals={
            h.name: {e: _to_distribution(h.evidence[e]) for e in evidence} for h in spec.hypotheses
        },
        description=spec.description,
        evidence_info=info,
    )


def load_event_model(path: str | Path) -> EventModel:
    """Read and validate an event-model YAML file; raises :class:`EventModelError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise EventModelError(str(path), [("<file>", f"cannot read: {exc.strerror}")]) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "<yaml>"
        problem = getattr(exc, "problem", None) or str(exc)
        raise EventModelError(str(path), [(where, f"invalid YAML: {problem}")]) from None
    return parse_event_model(data, source=str(path))


def dump_event_model(model: EventModel, path: str | Path) -> None:
    """Write ``model`` as a YAML event-model file."""
    Path(path).write_text(
        yaml.safe_dump(model.to_dict(), sort_keys=False, allow_unicode=True), encoding="utf-8"
    )


# ---------------------------------------------------------------------------
# Learning
# ---------------------------------------------------------------------------


def fit_model(
    model: EventModel,
    evidence: Mapping[str, ArrayLike],
    labels: ArrayLike,
    *,
    learn_priors: bool = False,
) -> EventModel:
    """Maximum-likelihood parameters of every conditional from labelled training data.

    ``evidence`` maps each evidence name to an array of shape (N,) of values
    (NaN = missing, ignored); ``labels`` (N,) holds the hypothesis name of each
    sample (for ``single`` models: H or its negation name). Each distribution keeps
    its family and structural parameters (threshold, histogram edges) and has the
    rest re-estimated on the samples of its hypothesis (:class:`Constant` is left
    as is). With ``learn_priors`` the priors become the label frequencies.
    Raises ValueError for unknown labels, mismatched lengths or too few samples.
    """
    lab = np.asarray(labels).astype(str)
    if lab.ndim != 1:
        raise ValueError(f"labels must be 1-D, got shape {lab.shape}")
    missing = [e for e in model.evidence if e not in evidence]
    if missing:
        raise ValueError(f"training data lacks evidence {missing}")
    values = {e: np.asarray(evidence[e], dtype=float) for e in model.evidence}
    for e, v in values.items():
        if v.shape != lab.shape:
            raise ValueError(f"evidence {e!r} has shape {v.shape}, labels have {lab.shape}")
    unknown = sorted(set(lab) - set(model.hypotheses))
    if unknown:
        raise ValueError(f"labels {unknown} are not hypotheses of {model.name!r}")

    conditionals: dict[str, dict[str, Distribution]] = {}
    for h in model.hypotheses:
        mask = lab == h
        conditionals[h] = {}
        for e in model.evidence:
            dist = model.conditionals[h][e]
            if isinstance(dist, Constant):
                conditionals[h][e] = dist
                continue
            if not mask.any():
                raise ValueError(f"no training samples labelled {h!r} to fit P({e} | {h})")
            try:
                conditionals[h][e] = dist.refit(values[e][mask])
            except ValueError as exc:
                raise ValueError(f"fitting P({e} | {h}): {exc}") from None

    priors = model.priors
    if learn_priors:
        counts = np.array([np.sum(lab == h) for h in model.hypotheses], dtype=float)
        priors = tuple(float(c) for c in counts / counts.sum())
    return EventModel(
        name=model.name,
        kind=model.kind,
        evidence=model.evidence,
        hypotheses=model.hypotheses,
        priors=priors,
        conditionals=conditionals,
        description=model.description,
        evidence_info=model.evidence_info,
    )
