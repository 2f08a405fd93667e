# SPDX-License-Identifier: MIT
# Clients of primd for other ecosystems.
subdir('c')
