# SPDX-License-Identifier: MIT
# learn: the methods: anechoic demixing, PCA, support vector regression, locally weighted
# regression, the trial (an action instance in the model's one frame) and the report of
# what training measured.
libprim_sources += files(
  'demix.c',
  'lwlr.c',
  'pca.c',
  'report.c',
  'svr.c',
  'trial.c',
)
