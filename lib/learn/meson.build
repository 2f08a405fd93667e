# SPDX-License-Identifier: MIT
# learn: the methods: anechoic demixing (demix.c, made of the files it names, from the spectral
# coordinates up), PCA, support vector regression, locally weighted regression, the trial (an
# action instance in the model's one frame) and the report of what training measured.
libprim_sources += files(
  'delay_cost.c',
  'delay_search.c',
  'demix.c',
  'fit.c',
  'free_fit.c',
  'linalg.c',
  'lwlr.c',
  'nonperiodic.c',
  'pca.c',
  'reconstruct.c',
  'refit.c',
  'report.c',
  'shared_fit.c',
  'spectral.c',
  'svr.c',
  'trial.c',
)
