/* SPDX-License-Identifier: MIT */
/*
 * plots.c - `prim train --plots DIR`: the paper's Fig. 4 to 7 drawn from the training
 * report, as SVG files a person can open in a browser:
 *   fig4-quality.svg   Q against the number of sources (PCA, free and shared delays, each
 *                      learning from and scored on the same trials), for normal steps and
 *                      all actions, whole actors held out (report "q")
 *   fig4-quality-take.svg  the same, whole takes held out (report "q_take"; not written for
 *                      a report without it)
 *   fig5-sources.svg   the periodic sources over one period, and s0 = cos(phi / 2)
 *   fig6-weights.svg   per joint, the weight magnitudes of s0 and of source 1 in each action
 *                      of one take
 *   fig7-lwlr.svg      the LWLR maps from step length and duration to one weight
 * Everything drawn comes from the report JSON, which is also what web/ draws.
 */
#include <jansson.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "plots.h"

#define W 640.0
#define H 400.0
#define ML 60.0 /* margins */
#define MR 150.0
#define MT 40.0
#define MB 50.0

static const char *const palette[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#ff7f0e",
                                      "#8c564b", "#e377c2", "#7f7f7f"};

struct axes {
    double x0, x1, y0, y1;
};

static double
px(const struct axes *a, double x)
{
    return ML + (x - a->x0) / (a->x1 - a->x0) * (W - ML - MR);
}

static double
py(const struct axes *a, double y)
{
    return H - MB - (y - a->y0) / (a->y1 - a->y0) * (H - MT - MB);
}

static FILE *
svg_open(const char *dir, const char *name, const char *title)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        fprintf(stderr, "prim: %s: cannot write\n", path);
        return NULL;
    }
    fprintf(f,
            "<svg xmlns='http://www.w3.org/2000/svg' width='%g' height='%g' "
            "font-family='sans-serif' font-size='12'>\n<rect width='100%%' height='100%%' "
            "fill='white'/>\n<text x='%g' y='22' font-size='15'>%s</text>\n",
            W, H, ML, title);
    return f;
}

static void
frame(FILE *f, const struct axes *a, const char *xlabel, const char *ylabel, int xticks,
      int yticks)
{
    fprintf(f, "<rect x='%g' y='%g' width='%g' height='%g' fill='none' stroke='#444'/>\n", ML,
            MT, W - ML - MR, H - MT - MB);
    for (int i = 0; i <= xticks; i++) {
        double x = a->x0 + (a->x1 - a->x0) * i / xticks;
        fprintf(f, "<text x='%g' y='%g' text-anchor='middle'>%.3g</text>\n", px(a, x),
                H - MB + 16, x);
    }
    for (int i = 0; i <= yticks; i++) {
        double y = a->y0 + (a->y1 - a->y0) * i / yticks;
        fprintf(f,
                "<line x1='%g' x2='%g' y1='%g' y2='%g' stroke='#ddd'/><text x='%g' y='%g' "
                "text-anchor='end'>%.3g</text>\n",
                ML, W - MR, py(a, y), py(a, y), ML - 6, py(a, y) + 4, y);
    }
    fprintf(f, "<text x='%g' y='%g' text-anchor='middle'>%s</text>\n", (ML + W - MR) / 2,
            H - 12, xlabel);
    fprintf(f,
            "<text x='16' y='%g' text-anchor='middle' transform='rotate(-90 16 %g)'>%s</text>\n",
            (MT + H - MB) / 2, (MT + H - MB) / 2, ylabel);
}

static void
legend(FILE *f, int row, const char *color, const char *dash, const char *label)
{
    double y = MT + 10 + 18 * row;
    fprintf(f,
            "<line x1='%g' x2='%g' y1='%g' y2='%g' stroke='%s' stroke-width='2' "
            "stroke-dasharray='%s'/><text x='%g' y='%g'>%s</text>\n",
            W - MR + 10, W - MR + 34, y, y, color, dash, W - MR + 40, y + 4, label);
}

/* A polyline of the numbers of a JSON array against x = x0 + i * dx (nulls break it). */
static void
polyline(FILE *f, const struct axes *a, json_t *ys, double x0, double dx, const char *color,
         const char *dash, bool dots)
{
    fprintf(f, "<polyline fill='none' stroke='%s' stroke-width='2' stroke-dasharray='%s' "
               "points='",
            color, dash);
    size_t i;
    json_t *v;
    json_array_foreach(ys, i, v)
    {
        if (json_is_number(v))
            fprintf(f, "%.2f,%.2f ", px(a, x0 + dx * (double)i), py(a, json_number_value(v)));
    }
    fputs("'/>\n", f);
    if (!dots)
        return;
    json_array_foreach(ys, i, v)
    {
        if (json_is_number(v))
            fprintf(f, "<circle cx='%.2f' cy='%.2f' r='3' fill='%s'/>\n",
                    px(a, x0 + dx * (double)i), py(a, json_number_value(v)), color);
    }
}

/* One grouping's curves: key "q" (whole actors held out) or "q_take" (whole takes). */
static int
fig4(const char *dir, json_t *report, const char *key)
{
    bool by_take = strcmp(key, "q_take") == 0;
    json_t *q = json_object_get(report, key);
    if (q == NULL && by_take)
        return 0;
    FILE *f = svg_open(dir, by_take ? "fig4-quality-take.svg" : "fig4-quality.svg",
                       by_take ? "Fig. 4: approximation quality Q (whole takes held out, "
                                 "residual after m and s0)"
                               : "Fig. 4: approximation quality Q (whole actors held out, "
                                 "residual after m and s0)");
    if (f == NULL)
        return 1;
    /* The lowest Q drawn decides the scale; it is at least 0.5 below 1 so curves separate. */
    double lo = 1.0;
    const char *methods[] = {"pca", "anechoic", "constrained"};
    const char *sets[] = {"action1", "all"};
    for (int m = 0; m < 3; m++)
        for (int s = 0; s < 2; s++) {
            size_t i;
            json_t *v;
            json_array_foreach(json_object_get(json_object_get(q, methods[m]), sets[s]), i, v)
            {
                if (json_is_number(v) && json_number_value(v) < lo)
                    lo = json_number_value(v);
            }
        }
    struct axes a = {1, 8, floor(fmax(lo, 0.0) * 10.0) / 10.0, 1.0};
    if (a.y0 > 0.5)
        a.y0 = 0.5;
    frame(f, &a, "number of periodic sources", "Q", 7, 5);
    /* What each method fits on a held-out trial: the free-delay model's Q owes to it. The
     * legend column is narrow, so the delays are tau there and this line says the rest. */
    fprintf(f,
            "<text x='%g' y='35' font-size='9'>the same training and held-out trials for every "
            "method; &#964;: delays; * &#964; also fitted on each held-out trial</text>\n",
            ML);
    const char *colors[] = {"#2ca02c", "#1f77b4", "#9467bd"};
    const char *labels[3][2] = {{"PCA, step", "PCA, all"},
                                {"free &#964;*, step", "free &#964;*, all"},
                                {"shared &#964;, step", "shared &#964;, all"}};
    int row = 0;
    for (int m = 0; m < 3; m++)
        for (int s = 0; s < 2; s++) {
            const char *dash = s == 0 ? "5,4" : "none";
            polyline(f, &a, json_object_get(json_object_get(q, methods[m]), sets[s]), 1, 1,
                     colors[m], dash, true);
            legend(f, row++, colors[m], dash, labels[m][s]);
        }
    /* The chosen model: 3 + 1 for steps, 5 + 1 over all actions, as circled in the paper. */
    json_t *chosen = json_object_get(report, "chosen");
    const char *which[] = {"action1", "all"};
    for (int s = 0; s < 2; s++) {
        json_t *c = json_object_get(chosen, which[s]);
        json_t *k = json_object_get(c, "periodic"), *qv = json_object_get(c, key);
        if (json_is_integer(k) && json_is_number(qv))
            fprintf(f, "<circle cx='%.2f' cy='%.2f' r='7' fill='none' stroke='#d62728' "
                       "stroke-width='2'/>\n",
                    px(&a, (double)json_integer_value(k)), py(&a, json_number_value(qv)));
    }
    legend(f, row, "#d62728", "none", "chosen model");
    fputs("</svg>\n", f);
    return fclose(f) != 0;
}

static int
fig5(const char *dir, json_t *report)
{
    json_t *sources = json_object_get(json_object_get(json_object_get(report, "figures"), "fig5"),
                                      "sources");
    FILE *f = svg_open(dir, "fig5-sources.svg", "Fig. 5: the learned sources over one period");
    if (f == NULL)
        return 1;
    double lo = -1.0, hi = 1.0;
    size_t j, n = 0;
    json_t *s;
    json_array_foreach(sources, j, s)
    {
        n = json_array_size(s);
        size_t i;
        json_t *v;
        json_array_foreach(s, i, v)
        {
            if (json_is_number(v)) {
                lo = fmin(lo, json_number_value(v));
                hi = fmax(hi, json_number_value(v));
            }
        }
    }
    struct axes a = {0, 2 * 3.14159265358979, lo, hi};
    frame(f, &a, "phase (rad)", "source value", 4, 4);
    /* s0 = cos(phi / 2), dashed, as in the paper. */
    json_t *s0 = json_array();
    for (int i = 0; i <= 64; i++)
        json_array_append_new(s0, json_real(cos(3.14159265358979 * i / 64.0)));
    polyline(f, &a, s0, 0, 2 * 3.14159265358979 / 64.0, "#000", "6,4", false);
    json_decref(s0);
    legend(f, 0, "#000", "6,4", "s0 = cos(phi/2)");
    json_array_foreach(sources, j, s)
    {
        char label[64];
        snprintf(label, sizeof(label), "source %zu%s", j + 1, j >= 3 ? " (act. 2, 3)" : "");
        polyline(f, &a, s, 0, n ? 2 * 3.14159265358979 / (double)n : 1, palette[j % 8], "none",
                 false);
        legend(f, (int)j + 1, palette[j % 8], "none", label);
    }
    fputs("</svg>\n", f);
    return fclose(f) != 0;
}

static int
fig6(const char *dir, json_t *report)
{
    json_t *fig = json_object_get(json_object_get(report, "figures"), "fig6");
    json_t *actions = json_object_get(fig, "actions"), *joints = json_object_get(fig, "joints");
    char title[256];
    const char *take = json_string_value(json_object_get(fig, "take"));
    snprintf(title, sizeof(title), "Fig. 6: weight magnitudes per joint, %s",
             take && take[0] ? take : "no take with all three actions");
    FILE *f = svg_open(dir, "fig6-weights.svg", title);
    if (f == NULL)
        return 1;
    size_t na = json_array_size(actions), nj = json_array_size(joints);
    /* Each panel has its own scale: s0 is not of unit norm, so its weights are smaller. */
    const char *keys[] = {"w0", "w1"};
    double hi[2] = {1e-9, 1e-9};
    size_t i;
    json_t *act;
    json_array_foreach(actions, i, act)
    {
        for (int k = 0; k < 2; k++) {
            size_t j;
            json_t *v;
            json_array_foreach(json_object_get(act, keys[k]), j, v)
            {
                if (json_is_number(v))
                    hi[k] = fmax(hi[k], json_number_value(v));
            }
        }
    }
    /* Two panels (s0 top, source 1 bottom); bars per joint, one colour per action. */
    double top = MT + 10, panel = (H - MT - MB - 20) / 2;
    double bw = nj && na ? (W - ML - MR) / (double)nj / (double)(na + 1) : 1;
    const char *names[] = {"s0 (non-periodic)", "source 1 (periodic)"};
    for (int k = 0; k < 2; k++) {
        double y0 = top + k * (panel + 20);
        fprintf(f, "<text x='%g' y='%g'>%s, |w| up to %.3g</text>\n", ML + 4, y0 + 12, names[k],
                hi[k]);
        json_array_foreach(actions, i, act)
        {
            size_t j;
            json_t *v;
            json_array_foreach(json_object_get(act, keys[k]), j, v)
            {
                double h = json_is_number(v) ? json_number_value(v) / hi[k] * (panel - 16) : 0;
                double x = ML + (double)j * (W - ML - MR) / (double)nj + bw * (double)i;
                fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='%s'/>\n",
                        x, y0 + panel - h, bw, h, palette[i % 8]);
            }
        }
    }
    size_t j;
    json_t *name;
    json_array_foreach(joints, j, name)
    {
        double x = ML + ((double)j + 0.5) * (W - ML - MR) / (double)nj;
        fprintf(f, "<text x='%.1f' y='%g' font-size='9' text-anchor='end' "
                   "transform='rotate(-60 %.1f %g)'>%s</text>\n",
                x, H - MB + 12, x, H - MB + 12, json_string_value(name));
    }
    json_array_foreach(actions, i, act)
    {
        char label[64];
        snprintf(label, sizeof(label), "%zu: %s", i + 1,
                 json_string_value(json_object_get(act, "action")));
        legend(f, (int)i, palette[i % 8], "none", label);
    }
    fputs("</svg>\n", f);
    return fclose(f) != 0;
}

/* A heat map with a blue-white-red scale symmetric about zero. */
static int
fig7(const char *dir, json_t *report)
{
    json_t *maps = json_object_get(
        json_object_get(json_object_get(report, "figures"), "fig7"), "maps");
    FILE *f = svg_open(dir, "fig7-lwlr.svg",
                       "Fig. 7: LWLR map to the source-1 weight of the left hip's flexion");
    if (f == NULL)
        return 1;
    const char *names[] = {"action1", "action2"};
    double pw = (W - ML - MR) / 2 - 10, ph = H - MT - MB;
    for (int m = 0; m < 2; m++) {
        json_t *map = json_object_get(maps, names[m]);
        double x0 = ML + m * (pw + 20);
        fprintf(f, "<text x='%g' y='%g'>%s) %s</text>\n", x0, MT - 4, m ? "b" : "a",
                m ? "action 2" : "action 1");
        if (map == NULL)
            continue;
        json_t *grid = json_object_get(map, "weight");
        double amax = 1e-12;
        size_t d, l;
        json_t *row, *v;
        json_array_foreach(grid, d, row) json_array_foreach(row, l, v)
        {
            if (json_is_number(v))
                amax = fmax(amax, fabs(json_number_value(v)));
        }
        size_t nd = json_array_size(grid), nl = nd ? json_array_size(json_array_get(grid, 0)) : 0;
        json_array_foreach(grid, d, row) json_array_foreach(row, l, v)
        {
            double t = json_is_number(v) ? json_number_value(v) / amax : 0;
            int r = t > 0 ? 255 : (int)(255 * (1 + t)), b = t < 0 ? 255 : (int)(255 * (1 - t));
            int g = (int)(255 * (1 - fabs(t)));
            fprintf(f, "<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='rgb(%d,%d,%d)'/>\n",
                    x0 + pw * (double)l / (double)nl, MT + ph * (1 - (double)(d + 1) / (double)nd),
                    pw / (double)nl + 0.5, ph / (double)nd + 0.5, r, g, b);
        }
        json_t *lr = json_object_get(map, "length_m"), *dr = json_object_get(map, "duration_s");
        fprintf(f,
                "<text x='%g' y='%g'>length %.2f .. %.2f m (right)</text>"
                "<text x='%g' y='%g'>duration %.2f .. %.2f s (up)</text>"
                "<text x='%g' y='%g'>|w| up to %.3g (red +, blue -)</text>\n",
                x0, H - MB + 14, json_number_value(json_array_get(lr, 0)),
                json_number_value(json_array_get(lr, 1)), x0, H - MB + 28,
                json_number_value(json_array_get(dr, 0)),
                json_number_value(json_array_get(dr, 1)), x0, H - MB + 42, amax);
    }
    fputs("</svg>\n", f);
    return fclose(f) != 0;
}

int
prim_tool_plots(const char *report_text, const char *dir)
{
    json_error_t jerr;
    json_t *report = json_loads(report_text, 0, &jerr);
    if (report == NULL) {
        fprintf(stderr, "prim: plots: the report is not JSON: %s\n", jerr.text);
        return 1;
    }
    mkdir(dir, 0777);
    int rc = fig4(dir, report, "q") | fig4(dir, report, "q_take") | fig5(dir, report) |
             fig6(dir, report) | fig7(dir, report);
    json_decref(report);
    if (rc == 0)
        fprintf(stderr, "prim: train: wrote %s/fig4-quality.svg, fig4-quality-take.svg, "
                        "fig5-sources.svg, fig6-weights.svg, fig7-lwlr.svg\n",
                dir);
    return rc ? 1 : 0;
}
