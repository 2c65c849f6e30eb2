"""Learning from the user's own drops (docs/model.md §10): the ordinal probit likelihood of the
outcomes given the simulated window ends, the maximum-likelihood fit of chosen drop-model inputs
with profile-likelihood intervals, the design of the next drop, and FIT.json.

Only :mod:`leaffab.dropfit.adapter` knows how the drop model is built and searched; everything else
sees window ends as functions of the fitted inputs.
"""
