/* SPDX-License-Identifier: MIT */
/*
 * plots.h - the training report drawn as SVG (plots.c).
 */
#ifndef PRIM_TOOL_PLOTS_H
#define PRIM_TOOL_PLOTS_H

/* Writes fig4..fig7 SVGs into dir (made if missing) from the report JSON. 0 or 1. */
int prim_tool_plots(const char *report_text, const char *dir);

#endif /* PRIM_TOOL_PLOTS_H */
