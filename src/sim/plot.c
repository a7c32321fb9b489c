/*
 * src/sim/plot.c -- a trajectory as CSV and as an SVG plot (symdyn/sim.h).
 *
 * The SVG is written by hand (no dependency): three panels stacked on a
 * shared time axis, each with a frame, grid lines at "round" ticks
 * (1, 2 or 5 times a power of ten), tick labels, a y-axis label with the
 * model's names and units, and a legend to the right.  Fixed geometry, so
 * the same trajectory always gives the same bytes.
 */
#include "symdyn/sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

sd_status sd_trajectory_csv(const sd_trajectory *tr, sd_buf *out)
{
    size_t n, k, i;
    if (!tr || !out)
        return SD_EINVAL;
    n = tr->n;
    sd_buf_puts(out, "t");
    for (i = 0; i < n; i++)
        sd_buf_printf(out, ",%s", sd_expr_name(sd_model_q(tr->model, i)));
    for (i = 0; i < n; i++)
        sd_buf_printf(out, ",%s", sd_expr_name(sd_model_qd(tr->model, i)));
    sd_buf_puts(out, ",T,U,E\n");
    for (k = 0; k < tr->npoints; k++) {
        sd_buf_printf(out, "%.17g", tr->t[k]);
        for (i = 0; i < 2 * n; i++)
            sd_buf_printf(out, ",%.17g", tr->x[k * 2 * n + i]);
        sd_buf_printf(out, ",%.17g,%.17g,%.17g\n", tr->T[k], tr->U[k], tr->E[k]);
    }
    return out->failed ? SD_ENOMEM : SD_OK;
}

/* Geometry (SVG user units = CSS pixels). */
#define W 960.0
#define PX0 90.0   /* left edge of the plot area */
#define PX1 760.0  /* right edge */
#define PH 220.0   /* height of a panel's plot area */
#define PGAP 70.0  /* space between panels (tick labels, title) */
#define PY0 50.0   /* top of the first panel */
#define MAXPTS 2000

static const char *const palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                      "#9467bd", "#8c564b", "#e377c2", "#17becf"};
#define NPAL (sizeof palette / sizeof palette[0])

typedef struct axis {
    double lo, hi, step;
} axis;

/* Round tick spacing: 1, 2 or 5 times a power of ten, about 5 intervals,
 * the range widened to whole ticks. */
static axis nice_axis(double lo, double hi)
{
    axis a;
    double span, raw, p, f;
    if (!(hi > lo)) {
        double m = fabs(lo) > 0 ? fabs(lo) * 0.1 : 1;
        lo -= m;
        hi += m;
    }
    span = hi - lo;
    if (span < 1e-12 * fmax(fabs(lo), fabs(hi))) { /* a constant up to rounding */
        double m = fmax(fabs(lo), 1e-300) * 1e-6;
        lo -= m;
        hi += m;
        span = hi - lo;
    }
    raw = span / 5;
    p = pow(10, floor(log10(raw)));
    f = raw / p;
    a.step = (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
    a.lo = floor(lo / a.step + 1e-9) * a.step;
    a.hi = ceil(hi / a.step - 1e-9) * a.step;
    if (a.hi <= a.lo)
        a.hi = a.lo + a.step;
    return a;
}

/* A tick value printed with as many decimals as the step needs. */
static void put_tick(sd_buf *b, double v, double step)
{
    int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    char s[64];
    if (fabs(v) < step * 1e-6)
        v = 0;
    if (fabs(v) >= 1e6 || (v != 0 && fabs(v) < 1e-4))
        snprintf(s, sizeof s, "%.3g", v);
    else
        snprintf(s, sizeof s, "%.*f", dec > 10 ? 10 : dec, v);
    sd_buf_puts(b, s);
}

static void text(sd_buf *b, double x, double y, const char *anchor, const char *extra,
                 const char *s)
{
    sd_buf_printf(b, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"%s\"%s aria-label=\"%s\">%s</text>\n",
                  x, y, anchor, extra, s, s);
}

typedef struct series {
    const char *name;
    const double *v; /* value k at v[k * stride] */
    size_t stride;
} series;

static size_t point_step(size_t np)
{
    return np <= MAXPTS + 1 ? 1 : (np - 1 + MAXPTS - 1) / MAXPTS;
}

static void panel(sd_buf *b, const sd_trajectory *tr, int idx, const char *id,
                  const char *ylabel, size_t ns, const series *sv, int xlabel)
{
    double top = PY0 + idx * (PH + PGAP), bot = top + PH;
    double lo = INFINITY, hi = -INFINITY, v;
    size_t np = tr->npoints, k, i, st = point_step(np);
    axis xa = nice_axis(tr->t[0], tr->t[np - 1]), ya;
    char buf[64];

    for (i = 0; i < ns; i++)
        for (k = 0; k < np; k++) {
            v = sv[i].v[k * sv[i].stride];
            lo = v < lo ? v : lo;
            hi = v > hi ? v : hi;
        }
    ya = nice_axis(lo, hi);
    /* The time axis ends at t_end, not at the next round number. */
    xa.hi = tr->t[np - 1] > xa.lo ? tr->t[np - 1] : xa.hi;

#define XPIX(x) (PX0 + ((x) - xa.lo) / (xa.hi - xa.lo) * (PX1 - PX0))
#define YPIX(y) (bot - ((y) - ya.lo) / (ya.hi - ya.lo) * PH)
    sd_buf_printf(b, "<g class=\"panel\" id=\"%s\">\n", id);
    sd_buf_printf(b,
                  "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#fff\" "
                  "stroke=\"#444\"/>\n",
                  PX0, top, PX1 - PX0, PH);
    /* Grid and tick labels. */
    for (v = ya.lo, k = 0; v <= ya.hi + ya.step * 1e-6 && k < 50; k++, v = ya.lo + k * ya.step) {
        double y = YPIX(v);
        sd_buf tb;
        sd_buf_printf(b, "<line class=\"grid\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n",
                      PX0, y, PX1, y);
        sd_buf_init(&tb, b->ctx);
        put_tick(&tb, v, ya.step);
        text(b, PX0 - 6, y + 4, "end", " class=\"tick\"", tb.data ? tb.data : "");
        sd_buf_free(&tb);
    }
    for (v = xa.lo, k = 0; v <= xa.hi + xa.step * 1e-6 && k < 50; k++, v = xa.lo + k * xa.step) {
        double x = XPIX(v);
        sd_buf tb;
        sd_buf_printf(b, "<line class=\"grid\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n",
                      x, top, x, bot);
        sd_buf_init(&tb, b->ctx);
        put_tick(&tb, v, xa.step);
        text(b, x, bot + 16, "middle", " class=\"tick\"", tb.data ? tb.data : "");
        sd_buf_free(&tb);
    }
    /* Axis labels: y rotated along the left edge, t under the panel. */
    snprintf(buf, sizeof buf, " class=\"ylabel\" transform=\"rotate(-90 %.1f %.1f)\"", PX0 - 62,
             top + PH / 2);
    text(b, PX0 - 62, top + PH / 2, "middle", buf, ylabel);
    if (xlabel)
        text(b, (PX0 + PX1) / 2, bot + 36, "middle", " class=\"xlabel\"", "t [s]");
    /* Series. */
    for (i = 0; i < ns; i++) {
        const char *col = palette[i % NPAL];
        const char *dash = i >= NPAL ? " stroke-dasharray=\"6 3\"" : "";
        sd_buf_printf(b,
                      "<polyline class=\"series\" data-name=\"%s\" fill=\"none\" "
                      "stroke=\"%s\" stroke-width=\"1.6\"%s points=\"",
                      sv[i].name, col, dash);
        for (k = 0; k < np; k += st) {
            sd_buf_printf(b, "%.2f,%.2f ", XPIX(tr->t[k]), YPIX(sv[i].v[k * sv[i].stride]));
            if (k + st >= np && k != np - 1)
                sd_buf_printf(b, "%.2f,%.2f ", XPIX(tr->t[np - 1]),
                              YPIX(sv[i].v[(np - 1) * sv[i].stride]));
        }
        if (b->len && !b->failed)
            b->data[b->len - 1] = '"';
        sd_buf_puts(b, "/>\n");
        /* Legend entry. */
        {
            double ly = top + 14 + 18 * (double)i;
            sd_buf_printf(b,
                          "<line class=\"legend\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" "
                          "y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2.5\"%s/>\n",
                          PX1 + 14, ly - 4, PX1 + 40, ly - 4, col, dash);
            text(b, PX1 + 46, ly, "start", " class=\"legend\"", sv[i].name);
        }
    }
    sd_buf_puts(b, "</g>\n");
#undef XPIX
#undef YPIX
}

/* "x [m], theta [rad]" or, when all share a unit, "theta1, theta2 [rad]". */
static void units_label(sd_buf *b, const sd_trajectory *tr, int vel)
{
    size_t n = tr->n, i;
    int same = 1;
    for (i = 1; i < n; i++)
        if (sd_model_coord_kind(tr->model, i) != sd_model_coord_kind(tr->model, 0))
            same = 0;
    for (i = 0; i < n; i++) {
        int rev = sd_model_coord_kind(tr->model, i) == SD_REVOLUTE;
        const char *unit = rev ? (vel ? "rad/s" : "rad") : (vel ? "m/s" : "m");
        const sd_expr *sym = vel ? sd_model_qd(tr->model, i) : sd_model_q(tr->model, i);
        sd_buf_printf(b, "%s%s", i ? ", " : "", sd_expr_name(sym));
        if (!same || i + 1 == n)
            sd_buf_printf(b, " [%s]", unit);
    }
}

sd_status sd_trajectory_svg(const sd_trajectory *tr, sd_buf *out)
{
    sd_ctx *ctx;
    size_t n, i;
    series *sv;
    sd_buf lab;
    double H;
    if (!tr || !out || tr->npoints < 2)
        return SD_EINVAL;
    ctx = tr->ctx;
    n = tr->n;
    sv = sd_ctx_alloc(ctx, (n > 3 ? n : 3) * sizeof *sv);
    if (!sv)
        return SD_ENOMEM;
    H = PY0 + 3 * (PH + PGAP);
    sd_buf_printf(out,
                  "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                  "viewBox=\"0 0 %.0f %.0f\" font-family=\"DejaVu Sans, Helvetica, Arial, "
                  "sans-serif\" font-size=\"13\">\n"
                  "<style>.grid{stroke:#ddd;stroke-width:1}.tick{fill:#333;font-size:11px}"
                  ".ylabel,.xlabel{fill:#000;font-size:13px}.title{font-size:16px;"
                  "font-weight:bold}</style>\n"
                  "<rect width=\"100%%\" height=\"100%%\" fill=\"#fff\"/>\n",
                  W, H, W, H);
    {
        char title[256];
        snprintf(title, sizeof title, "%s: %zu points, t = 0 .. %.6g s",
                 sd_model_name(tr->model), tr->npoints, tr->t[tr->npoints - 1]);
        text(out, (PX0 + PX1) / 2, 28, "middle", " class=\"title\"", title);
    }
    for (i = 0; i < n; i++) {
        sv[i].name = sd_expr_name(sd_model_q(tr->model, i));
        sv[i].v = tr->x + i;
        sv[i].stride = 2 * n;
    }
    sd_buf_init(&lab, ctx);
    units_label(&lab, tr, 0);
    panel(out, tr, 0, "panel-coordinates", lab.data ? lab.data : "", n, sv, 0);
    for (i = 0; i < n; i++) {
        sv[i].name = sd_expr_name(sd_model_qd(tr->model, i));
        sv[i].v = tr->x + n + i;
    }
    lab.len = 0;
    units_label(&lab, tr, 1);
    panel(out, tr, 1, "panel-velocities", lab.data ? lab.data : "", n, sv, 0);
    sv[0].name = "T";
    sv[0].v = tr->T;
    sv[1].name = "U";
    sv[1].v = tr->U;
    sv[2].name = "E";
    sv[2].v = tr->E;
    for (i = 0; i < 3; i++)
        sv[i].stride = 1;
    panel(out, tr, 2, "panel-energy", "energy T, U, E = T + U [J]", 3, sv, 1);
    sd_buf_puts(out, "</svg>\n");
    sd_ctx_dealloc(ctx, sv, (n > 3 ? n : 3) * sizeof *sv);
    if (lab.failed)
        out->failed = 1;
    sd_buf_free(&lab);
    return out->failed ? SD_ENOMEM : SD_OK;
}
