# SPDX-License-Identifier: MIT
# model: the model file (load, save, the report), its tables for synthesis (runtime, the SVR
# evaluator), training that builds it and eval that scores a take with it.
libprim_sources += files(
  'model.c',
  'quality.c',
  'runtime.c',
  'source_table.c',
  'train.c',
)
