"""Model selection: fit every candidate, rank by a penalised robust likelihood, check on held-out speeds.

Deviance D = Σ ρ((r/s)²) with the soft_l1 ρ of the fit and one common scale s for all candidates (the
smallest robust residual scale among them, i.e. the noise level of the best description). AIC = D + 2k,
BIC = D + k ln n. The selected model has the lowest BIC among the candidates whose every effect is material
(switching it off at the fitted values changes the curve by at least 1.5 s at the 90th percentile); an effect's evidence is the BIC it saves
(BIC without it − BIC with it, > 0 for present effects). Thermal and slip-velocity friction are reported as
both consistent when swapping one for the other costs less than ``ambiguity_bic``.

Noise floor: where the table carries its source's own uncertainty (``creepage_std``, ``traction_coeff_std``:
a reconstruction from a recording), s becomes a per-row scale sigma_i (:func:`noise_floor`) in the deviance,
the materiality test and the outlier mask. A creepage error moves a point along the curve, so on the steep
linear part sigma_i is large: a creepage offset or a reduced slope must then show beyond the data's own
creepage uncertainty. Tables without those columns (CSV tests, synthetic data) are diagnosed as before.

Held-out check: leave one speed group out (refit on the others, warm-started, predict the group left out);
with a single speed group, 5 seeded random folds. RMSE and MAE count the inliers: points that neither the
baseline nor the extended model fits within 5 s are outliers and left out of both.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .effects import EFFECTS, FALLING_FRICTION, NULL_VALUES, SLIP, THERMAL, Conditions, Model, candidate_models
from .fit import FitResult, fit_model, robust_scale, soft_l1
from .io import ContactOptions
from .table import CreepTable

OUTLIER_SCALES = 5.0
#: an effect is named only if switching it off changes the fitted curve by this many scales (90th pct.)
MATERIAL_SCALES = 1.5


@dataclass(frozen=True, eq=False)
class Candidate:
    """A fitted candidate with its penalised likelihoods."""

    fit: FitResult
    deviance: float
    aic: float
    bic: float

    @property
    def model(self) -> Model:
        return self.fit.model


@dataclass(frozen=True)
class Verdict:
    """Whether one effect is present, and the BIC it saves (> 0 supports it)."""

    name: str
    present: bool
    delta_bic: float
    consistent: bool = False


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """Everything ``bench diagnose`` reports.

    Attributes
    ----------
    table, cond : the data and its contact conditions
    candidates : every fitted model; baseline, selected : two of them
    scale : common residual scale s [-]; inliers : mask (n,)
    verdicts : one per catalogue effect; ambiguous : pairs of effects the data cannot separate
    heldout : held-out predictions (n,) by model name; cv_kind : 'speed groups' or 'random folds'
    """

    table: CreepTable
    cond: Conditions
    candidates: tuple[Candidate, ...]
    baseline: Candidate
    selected: Candidate
    scale: float
    inliers: np.ndarray
    verdicts: tuple[Verdict, ...]
    ambiguous: tuple[tuple[str, str], ...]
    heldout: dict[str, np.ndarray]
    cv_kind: str

    @property
    def causes(self) -> list[str]:
        return list(self.selected.model.effects)

    def candidate(self, model: Model) -> Candidate | None:
        return next((c for c in self.candidates if c.model == model), None)

    def rmse(self, residuals: np.ndarray) -> float:
        return float(np.sqrt(np.mean(residuals[self.inliers] ** 2)))

    def mae(self, residuals: np.ndarray) -> float:
        return float(np.mean(np.abs(residuals[self.inliers])))

    def heldout_residuals(self, model: Model) -> np.ndarray:
        return self.table.traction_coeff - self.heldout[model.name]


def _folds(table: CreepTable, seed: int) -> tuple[str, list[np.ndarray]]:
    keys = table.group_keys
    if keys.size >= 2:
        return "speed groups", [table.group == k for k in keys]
    order = np.random.default_rng(seed).permutation(len(table))
    return "random folds", [np.isin(np.arange(len(table)), part) for part in np.array_split(order, 5)]


def heldout_prediction(fit: FitResult, cond: Conditions, measured: np.ndarray, folds: list[np.ndarray], *,
                       sigma: float) -> np.ndarray:
    """Predictions (n,) of ``fit.model`` for each fold from a refit on the other folds."""
    out = np.empty(measured.size)
    for mask in folds:
        train = ~mask
        refit = fit_model(fit.model, cond.select(train), measured[train], sigma=sigma, start=fit.values)
        out[mask] = fit.model.predict(cond.select(mask), refit.values)
    return out


def noise_floor(table: CreepTable, cond: Conditions, fit: FitResult, scale: float) -> np.ndarray | float:
    """Per-row residual scale (n,) [-]: s combined with the source's own uncertainty, where it has one.

    sigma_i^2 = s^2 + std(F/N)_i^2 + (slope_i std(xi)_i)^2, slope_i = d(F/N)/d(xi) of ``fit`` (the best
    description) at the row: an error of the measured creepage moves the point along the curve, which on its
    steep linear part is a large force error. Without ``creepage_std`` / ``traction_coeff_std`` columns: s.
    """
    if table.creepage_std is None and table.traction_coeff_std is None:
        return scale
    var = np.full(len(table), scale ** 2)
    if table.traction_coeff_std is not None:
        var += table.traction_coeff_std ** 2
    if table.creepage_std is not None:
        h = np.maximum(table.creepage_std, 1e-5)
        up, down = (fit.model.predict(replace(cond, creepage=cond.creepage + d), fit.values) for d in (h, -h))
        var += (0.5 * (up - down) / h * table.creepage_std) ** 2
    return np.sqrt(var)


def material_scales(model: Model, cond: Conditions, values: dict[str, float], effect: str,
                    sigma: np.ndarray | float) -> float:
    """90th percentile of |change of F/N| / sigma when ``effect`` is switched off at the fitted values."""
    change = model.predict(cond, values) - model.predict(cond, {**values, **NULL_VALUES[effect]})
    return float(np.quantile(np.abs(change) / sigma, 0.9))


def diagnose(table: CreepTable, options: ContactOptions = ContactOptions(), *, sigma: float = 0.02,
             max_effects: int = 2, ambiguity_bic: float = 10.0, seed: int = 0) -> Diagnosis:
    """Fit the baseline and every candidate extension, select by BIC, cross-validate, name the causes."""
    cond = Conditions.from_table(table, options.contact(table))
    y = table.traction_coeff
    fits = [fit_model(m, cond, y, sigma=sigma) for m in candidate_models(max_effects)]
    best = min(fits, key=lambda f: robust_scale(f.residuals))
    scale = robust_scale(best.residuals)
    floor = noise_floor(table, cond, best, scale)
    n = y.size
    candidates = []
    for f in fits:
        d = float(np.sum(soft_l1((f.residuals / floor) ** 2)))
        candidates.append(Candidate(f, d, d + 2 * f.n_params, d + f.n_params * np.log(n)))
    by_model = {c.model: c for c in candidates}
    baseline = by_model[Model()]
    material = [c for c in candidates
                if all(material_scales(c.model, cond, c.fit.values, e, floor) >= MATERIAL_SCALES
                       for e in c.model.effects)]
    selected = min(material, key=lambda c: c.bic)
    chosen = set(selected.model.effects)

    ambiguous = []
    for falling in FALLING_FRICTION & chosen:
        other = next(iter(FALLING_FRICTION - {falling}))
        swap = by_model.get(Model(tuple(chosen - {falling} | {other})))
        if swap is not None and swap.bic - selected.bic < ambiguity_bic:
            ambiguous.append(tuple(sorted((falling, other))))

    verdicts = []
    for effect in EFFECTS:
        if effect in chosen:
            delta = by_model[selected.model.without(effect)].bic - selected.bic
        else:
            with_it = [c.bic for c in candidates if effect in c.model.effects]
            delta = selected.bic - min(with_it) if with_it else float("nan")
        consistent = any(effect in pair for pair in ambiguous)
        verdicts.append(Verdict(effect, effect in chosen, float(delta), consistent))

    both_out = ((np.abs(selected.fit.residuals) > OUTLIER_SCALES * floor)
                & (np.abs(baseline.fit.residuals) > OUTLIER_SCALES * floor))
    cv_kind, folds = _folds(table, seed)
    checked = {baseline.model, selected.model, *(selected.model.without(e) for e in chosen)}
    for pair in ambiguous:
        checked |= {c.model for c in candidates if set(c.model.effects) == chosen ^ set(pair)}
    heldout = {m.name: heldout_prediction(by_model[m].fit, cond, y, folds, sigma=sigma) for m in checked}
    return Diagnosis(table, cond, tuple(candidates), baseline, selected, scale, ~both_out, tuple(verdicts),
                     tuple(ambiguous), heldout, cv_kind)


#: what separates two explanations the data could not tell apart
SEPARATE_BY = {
    (SLIP, THERMAL): "measure at a second speed (and a second load): thermal friction falls with "
                     "Theta ~ sqrt(v0) xi F, slip-velocity friction with w = v0 xi",
}
