/* tests/test_determinism.c -- the same model gives byte-identical C, text
 * and LaTeX output, every time.
 *
 * In process: 20 runs per model, each in a fresh context whose allocator
 * places blocks differently every run (odd runs bump down through an arena,
 * so later blocks get LOWER addresses; even runs pad each block by a varying
 * amount): any order that depends on pointers or hashes of pointers shows up
 * as a difference.  Then the same under a locale with a decimal comma
 * (de_DE.UTF-8 or another one; fixture.h builds de_DE with localedef when
 * none is installed), set with setlocale() in this process: the output must
 * equal the C-locale output.
 *
 * Through the CLI: 20 runs of `symdyn c|text|latex` of planar2 (and a few of
 * the other models) with ASLR as usual and LC_ALL=de_DE.UTF-8 in the
 * environment when that locale exists (the CLI never calls setlocale, so
 * this only proves that nothing reads the environment's locale). */
#define _POSIX_C_SOURCE 200809L
#include <locale.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "symdyn/symdyn.h"
#include "fixture.h"

#define RUNS 20

/* planar2 and arm3 always (planar2 must exist), then up to four more lecture
 * examples, sorted by name. */
static const char *models[8] = {"examples/lecture/planar2.sdm", "examples/arm3.sdm"};
static char model_names[6][256];
static size_t nmodels = 2;

static int cmp_name(const void *a, const void *b)
{
    return strcmp((const char *)a, (const char *)b);
}

static void find_models(void)
{
    char all[TEST_MAX_EXAMPLES][256], names[TEST_MAX_EXAMPLES][256];
    size_t nall = test_lecture_examples(all, TEST_MAX_EXAMPLES), n = 0, i;
    for (i = 0; i < nall; i++)
        if (strcmp(all[i], "examples/lecture/planar2.sdm") != 0) memcpy(names[n++], all[i], sizeof all[i]);
    qsort(names, n, sizeof names[0], cmp_name);
    for (i = 0; i < n && nmodels < 6; i++) {
        memcpy(model_names[nmodels], names[i], sizeof names[0]);
        models[nmodels] = model_names[nmodels];
        nmodels++;
    }
}

/* ------------------------------------------------------------------------ */
/* An allocator that moves blocks around between runs                        */

typedef struct arena_chunk {
    struct arena_chunk *next;
    unsigned char *base, *top; /* bump pointer moves down from base + size */
} arena_chunk;

typedef struct shuffle_alloc {
    int mode;        /* 0: malloc with padding, 1: downward arena */
    size_t pad;      /* mode 0: extra bytes per block */
    arena_chunk *chunks;
    size_t chunk_size;
} shuffle_alloc;

#define HDR 16

static void *arena_get(shuffle_alloc *s, size_t n)
{
    n = (n + HDR + 15) & ~(size_t)15;
    arena_chunk *c = s->chunks;
    if (!c || (size_t)(c->top - c->base) < n) {
        size_t sz = n > s->chunk_size ? n : s->chunk_size;
        c = malloc(sizeof *c);
        if (!c) return NULL;
        c->base = malloc(sz);
        if (!c->base) {
            free(c);
            return NULL;
        }
        c->top = c->base + sz;
        c->next = s->chunks;
        s->chunks = c;
    }
    c->top -= n;
    return c->top;
}

static void *shuffle_fn(void *ud, void *ptr, size_t osize, size_t nsize)
{
    shuffle_alloc *s = ud;
    if (s->mode == 0) {
        unsigned char *blk = ptr ? (unsigned char *)ptr - HDR - s->pad : NULL;
        if (nsize == 0) {
            free(blk);
            return NULL;
        }
        unsigned char *nb = realloc(blk, nsize + HDR + s->pad);
        return nb ? nb + HDR + s->pad : NULL;
    }
    /* Arena: frees are no-ops (all is released with the arena). */
    if (nsize == 0) return NULL;
    unsigned char *nb = arena_get(s, nsize);
    if (!nb) return NULL;
    nb += HDR;
    if (ptr) memcpy(nb, ptr, osize < nsize ? osize : nsize);
    return nb;
}

static void shuffle_release(shuffle_alloc *s)
{
    while (s->chunks) {
        arena_chunk *c = s->chunks;
        s->chunks = c->next;
        free(c->base);
        free(c);
    }
}

/* ------------------------------------------------------------------------ */

typedef struct outputs {
    char *c, *text, *latex;
    size_t nc, ntext, nlatex;
    char err[200];
} outputs;

static void outputs_free(outputs *o)
{
    free(o->c);
    free(o->text);
    free(o->latex);
    memset(o, 0, sizeof *o);
}

static char *dup_buf(const sd_buf *b, size_t *n)
{
    *n = b->len;
    char *p = malloc(b->len + 1);
    if (p) {
        if (b->len) memcpy(p, b->data, b->len);
        p[b->len] = 0;
    }
    return p;
}

static int generate(const char *path, int run, outputs *o)
{
    shuffle_alloc s;
    memset(&s, 0, sizeof s);
    s.mode = run % 2;
    s.pad = (size_t)((run * 37) % 11) * 16;
    s.chunk_size = (size_t)16 << 20;
    memset(o, 0, sizeof *o);
    sd_ctx *ctx = sd_ctx_new(shuffle_fn, &s);
    if (!ctx) {
        snprintf(o->err, sizeof o->err, "no context");
        shuffle_release(&s);
        return -1;
    }
    /* Unrelated nodes first, different every run, to shift what the model
     * creates in the hash table and the node arrays. */
    for (int k = 0; k < run * 3; k++) {
        char nm[32];
        snprintf(nm, sizeof nm, "junk%d", (run * 7919 + k * 104729) % 100003);
        sd_expr_sin(ctx, sd_expr_add(ctx, sd_expr_sym(ctx, nm), sd_expr_int(ctx, k)));
    }
    sd_model *m = sd_model_load(ctx, path);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    int rc = -1;
    if (d) {
        sd_buf b1, b2, b3;
        sd_buf_init(&b1, ctx);
        sd_buf_init(&b2, ctx);
        sd_buf_init(&b3, ctx);
        if (sd_codegen_c(d, NULL, &b1) == SD_OK && sd_emit_text(d, &b2) == SD_OK &&
            sd_emit_latex(d, &(sd_latex_opts){.standalone = 1}, &b3) == SD_OK) {
            o->c = dup_buf(&b1, &o->nc);
            o->text = dup_buf(&b2, &o->ntext);
            o->latex = dup_buf(&b3, &o->nlatex);
            rc = o->c && o->text && o->latex ? 0 : -1;
        }
        sd_buf_free(&b1);
        sd_buf_free(&b2);
        sd_buf_free(&b3);
    }
    if (rc != 0) snprintf(o->err, sizeof o->err, "%s", sd_ctx_errmsg(ctx));
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    shuffle_release(&s);
    return rc;
}

static size_t first_diff(const char *a, size_t na, const char *b, size_t nb)
{
    size_t i = 0;
    while (i < na && i < nb && a[i] == b[i]) i++;
    return i;
}

static int same(const char *what, const char *path, int run, const char *a, size_t na,
                const char *b, size_t nb)
{
    if (na == nb && memcmp(a, b, na) == 0) return 1;
    size_t at = first_diff(a, na, b, nb);
    fprintf(stderr, "%s: %s of run %d differs at byte %zu: \"%.40s\" vs \"%.40s\"\n", path, what,
            run, at, at < na ? a + at : "", at < nb ? b + at : "");
    return 0;
}

static int file_exists(const char *p)
{
    return access(p, R_OK) == 0;
}

/* A locale with a decimal comma (built with localedef where none is
 * installed, see fixture.h): its name in name (empty when there is none),
 * and this process back in the "C" locale; test_locale_end when done. */
static void comma_locale(test_locale *l, char *name, size_t size)
{
    static const char *const names[] = {"de_DE.UTF-8", "de_DE.utf8", "de_DE", "fr_FR.UTF-8",
                                        "fr_FR.utf8", "nl_NL.UTF-8", "ru_RU.UTF-8"};
    const char *got = test_locale_begin(l, names, sizeof names / sizeof names[0], "de_DE")
                          ? setlocale(LC_NUMERIC, NULL)
                          : NULL;
    snprintf(name, size, "%s", got ? got : "");
    setlocale(LC_ALL, "C");
}

TEST(in_process_runs)
{
    test_locale tl;
    char name[64];
    comma_locale(&tl, name, sizeof name);
    const char *loc = name[0] ? name : NULL;
    int models_done = 0;
    for (size_t mi = 0; mi < nmodels; mi++) {
        const char *path = models[mi];
        if (!file_exists(path)) {
            CHECK_MSG(mi != 0, "%s missing (run from the repository root)", path);
            if (mi != 0) printf("%s: missing, skipped\n", path);
            continue;
        }
        outputs ref;
        int rc = generate(path, 0, &ref);
        CHECK_MSG(rc == 0, "%s: %s", path, ref.err);
        if (rc != 0) continue;
        int diffs = 0;
        for (int phase = 0; phase < (loc ? 2 : 1); phase++) {
            if (phase == 1) CHECK(setlocale(LC_ALL, loc) != NULL);
            for (int run = phase ? 0 : 1; run < RUNS; run++) {
                outputs o;
                rc = generate(path, run, &o);
                CHECK_MSG(rc == 0, "%s run %d: %s", path, run, o.err);
                if (rc == 0) {
                    int ok = same("C", path, run, ref.c, ref.nc, o.c, o.nc);
                    ok &= same("text", path, run, ref.text, ref.ntext, o.text, o.ntext);
                    ok &= same("LaTeX", path, run, ref.latex, ref.nlatex, o.latex, o.nlatex);
                    CHECK_MSG(ok, "%s run %d%s: output differs", path, run,
                              phase ? " (decimal-comma locale)" : "");
                    diffs += !ok;
                }
                outputs_free(&o);
                if (diffs > 3) break;
            }
            setlocale(LC_ALL, "C");
        }
        outputs_free(&ref);
        models_done++;
    }
    CHECK(models_done > 0);
    test_locale_end(&tl);
    if (loc) printf("in process: %d model(s) x %d runs, also under %s\n", models_done, RUNS, loc);
    else printf("in process: %d model(s) x %d runs; no decimal-comma locale installed "
                "(and localedef could not build de_DE): locale check skipped\n", models_done, RUNS);
}

/* ------------------------------------------------------------------------ */
/* The CLI                                                                   */


TEST(cli_runs)
{
    const char *exe = getenv("SYMDYN_CLI");
    if (!exe || !exe[0] || access(exe, X_OK) != 0) {
        printf("SYMDYN_CLI not set: CLI runs skipped\n");
        CHECK(!exe || !exe[0] || access(exe, X_OK) != 0);
        return;
    }
    test_locale tl;
    char name[64];
    comma_locale(&tl, name, sizeof name);
    const char *loc = name[0] ? name : NULL;
    char tmpl[] = "/tmp/symdyn_det_XXXXXX";
    char *dir = mkdtemp(tmpl);
    CHECK(dir != NULL);
    if (!dir) return;
    const char *cmds[] = {"c", "text", "latex"};
    char out[512], cmd[2048];
    snprintf(out, sizeof out, "%s/out", dir);
    for (size_t mi = 0; mi < nmodels; mi++) {
        if (!file_exists(models[mi])) continue;
        int runs = mi == 0 ? RUNS : 3;
        for (size_t ci = 0; ci < 3; ci++) {
            char *ref = NULL;
            size_t nref = 0;
            for (int run = 0; run < runs; run++) {
                snprintf(cmd, sizeof cmd, "%s%s%s'%s' %s %s >'%s' 2>/dev/null",
                         loc && run % 2 ? "LC_ALL=" : "", loc && run % 2 ? loc : "",
                         loc && run % 2 ? " " : "", exe, cmds[ci], models[mi], out);
                int st = system(cmd);
                CHECK_MSG(st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0, "%s failed", cmd);
                size_t n = 0;
                char *o = test_read_file(out, &n);
                CHECK(o != NULL && n > 0);
                if (!o) continue;
                if (!ref) {
                    ref = o;
                    nref = n;
                    continue;
                }
                CHECK_MSG(same(cmds[ci], models[mi], run, ref, nref, o, n), "%s differs", cmd);
                free(o);
            }
            free(ref);
        }
    }
    CHECK_MSG(test_rmtree(dir) == 0, "cannot remove %s", dir);
    test_locale_end(&tl);
    printf("CLI: %d runs of c/text/latex of %s%s%s\n", RUNS, models[0],
           loc ? ", every other one with LC_ALL=" : "; LC_ALL variation skipped (no locale)",
           loc ? loc : "");
}

int main(void)
{
    find_models();
    RUN(in_process_runs);
    RUN(cli_runs);
    return TEST_REPORT();
}
