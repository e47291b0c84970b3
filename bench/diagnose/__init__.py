"""Confront creep models with measured creep curves: tables, synthetic data, effects, fits, diagnosis.

Modules: :mod:`.table` (the creep-table type shared by every data source), :mod:`.io` (CSV input),
:mod:`.synth` (measured-like data from a truth model), :mod:`.effects` (the catalogue of model extensions),
:mod:`.fit` (robust least squares), :mod:`.select` (model selection), :mod:`.report` and :mod:`.plots`.
"""
