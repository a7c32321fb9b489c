/* tests/test_fault_injection.c -- out-of-memory handling and leaks.
 *
 * An allocator callback (sd_alloc_fn) fails the N-th allocation.  For
 * N = 1, 2, ... until a run succeeds, the pipeline
 *     sd_model_read (text of examples/lecture/planar2.sdm, so no file I/O)
 *     -> sd_model_derive -> sd_codegen_c -> sd_emit_text -> sd_emit_latex
 * must either succeed or fail with status SD_ENOMEM and a message, never
 * crash; and after freeing everything and sd_ctx_free the allocator must see
 * zero outstanding bytes and blocks (the leak check, besides LeakSanitizer in
 * the sanitizer build).  Every block carries a header with its size, so a
 * free or realloc with the wrong osize is caught too.
 *
 * Two failure modes: "one-shot" fails only the N-th call (later calls
 * succeed again, so a library that keeps going after a failure is caught
 * reporting success), "persistent" fails every call from the N-th on.
 * For large allocation counts N is sampled (all N up to 1500, then evenly);
 * SYMDYN_FAULT_ALL=1 in the environment tries every N.
 *
 * Then the CLI: `symdyn c MODEL -o /dev/full` must fail with a message and a
 * non-zero exit, and a failing run must leave an existing output file as it
 * was (tests/test_cli.c covers the ordinary error exits; this file covers
 * the write-failure side). */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "symdyn/symdyn.h"
#include "test.h"

#define EXAMPLE "examples/lecture/planar2.sdm"

typedef struct fault_alloc {
    size_t calls;      /* allocation requests (fresh and growing) so far */
    size_t fail_at;    /* 0: never fail */
    int persistent;    /* fail every call from fail_at on */
    size_t injected;   /* failures returned */
    long long bytes;   /* outstanding bytes */
    long long blocks;  /* outstanding blocks */
    size_t bad_osize;  /* frees/reallocs whose osize did not match */
} fault_alloc;

/* 16 bytes keep the user pointer aligned for any type. */
#define HDR 16

static void *fa_fn(void *ud, void *ptr, size_t osize, size_t nsize)
{
    fault_alloc *fa = ud;
    unsigned char *blk = ptr ? (unsigned char *)ptr - HDR : NULL;
    if (blk) {
        size_t stored;
        memcpy(&stored, blk, sizeof stored);
        if (stored != osize) fa->bad_osize++;
        osize = stored; /* keep the books right even when the caller is wrong */
    }
    if (nsize == 0) {
        if (blk) {
            fa->bytes -= (long long)osize;
            fa->blocks--;
            free(blk);
        }
        return NULL;
    }
    fa->calls++;
    if (fa->fail_at && (fa->calls == fa->fail_at || (fa->persistent && fa->calls > fa->fail_at))) {
        fa->injected++;
        return NULL;
    }
    unsigned char *nb = realloc(blk, nsize + HDR);
    if (!nb) return NULL;
    if (blk) fa->bytes -= (long long)osize;
    else fa->blocks++;
    fa->bytes += (long long)nsize;
    memcpy(nb, &nsize, sizeof nsize);
    return nb + HDR;
}

static char *example_text;
static size_t example_len;


typedef struct run_result {
    int ok;            /* the whole pipeline succeeded */
    int no_ctx;        /* sd_ctx_new itself failed */
    sd_status status;  /* context status at the end */
    int has_msg;       /* a non-empty message */
    char msg[160];
} run_result;

static run_result run_pipeline(fault_alloc *fa)
{
    run_result r;
    memset(&r, 0, sizeof r);
    sd_ctx *ctx = sd_ctx_new(fa_fn, fa);
    if (!ctx) {
        r.no_ctx = 1;
        r.status = SD_ENOMEM;
        return r;
    }
    sd_model *m = sd_model_read(ctx, EXAMPLE, example_text, example_len);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    int ok = d != NULL;
    if (ok) {
        sd_buf b;
        sd_buf_init(&b, ctx);
        ok = sd_codegen_c(d, NULL, &b) == SD_OK && !b.failed && b.len > 0;
        sd_buf_free(&b);
    }
    if (ok) {
        sd_buf b;
        sd_buf_init(&b, ctx);
        ok = sd_emit_text(d, &b) == SD_OK && !b.failed && b.len > 0;
        sd_buf_free(&b);
    }
    if (ok) {
        sd_buf b;
        sd_buf_init(&b, ctx);
        ok = sd_emit_latex(d, &(sd_latex_opts){.standalone = 1}, &b) == SD_OK && !b.failed && b.len > 0;
        sd_buf_free(&b);
    }
    r.ok = ok;
    r.status = sd_ctx_status(ctx);
    const char *msg = sd_ctx_errmsg(ctx);
    r.has_msg = msg && msg[0];
    snprintf(r.msg, sizeof r.msg, "%s", msg ? msg : "(null)");
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return r;
}

static int check_run(fault_alloc *fa, const run_result *r, const char *mode)
{
    int fails_before = test_failures;
    if (fa->injected == 0) {
        CHECK_MSG(r->ok, "%s N=%zu: no failure injected but the run failed: %s", mode, fa->fail_at,
                  r->msg);
    } else if (!r->no_ctx) {
        CHECK_MSG(!r->ok, "%s N=%zu: an allocation failed but the run reported success", mode,
                  fa->fail_at);
        CHECK_MSG(r->status == SD_ENOMEM, "%s N=%zu: status %d, not SD_ENOMEM (%s)", mode,
                  fa->fail_at, (int)r->status, r->msg);
        CHECK_MSG(r->has_msg, "%s N=%zu: no error message", mode, fa->fail_at);
    }
    CHECK_MSG(fa->bytes == 0 && fa->blocks == 0, "%s N=%zu: leak of %lld bytes in %lld blocks",
              mode, fa->fail_at, fa->bytes, fa->blocks);
    CHECK_MSG(fa->bad_osize == 0, "%s N=%zu: %zu frees with a wrong osize", mode, fa->fail_at,
              fa->bad_osize);
    return test_failures == fails_before;
}

/* The N to try: all of 1..total when total is small or SYMDYN_FAULT_ALL is
 * set, else 1..1500, about 1500 evenly spread ones, and the last 20. */
static size_t next_n(size_t n, size_t total, int all)
{
    if (all || total <= 3000 || n < 1500 || n + 20 >= total) return n + 1;
    size_t step = (total - 1500) / 1500;
    if (step < 1) step = 1;
    size_t nx = n + step;
    return nx + 20 >= total ? total - 20 : nx;
}

TEST(fail_nth_allocation)
{
    example_text = test_read_file(EXAMPLE, &example_len);
    CHECK_MSG(example_text != NULL, "cannot read %s (run from the repository root)", EXAMPLE);
    if (!example_text) return;

    fault_alloc fa;
    memset(&fa, 0, sizeof fa);
    run_result clean = run_pipeline(&fa);
    CHECK_MSG(clean.ok, "the pipeline fails without fault injection: %s", clean.msg);
    check_run(&fa, &clean, "clean");
    size_t total = fa.calls;
    CHECK(total > 0);
    if (!clean.ok) return;

    const char *env = getenv("SYMDYN_FAULT_ALL");
    int all = env && env[0] == '1';
    for (int persistent = 0; persistent <= 1; persistent++) {
        const char *mode = persistent ? "persistent" : "one-shot";
        size_t tried = 0, failing = 0, reported = 0;
        int succeeded = 0;
        /* Past the clean run's count no allocation can fail: a run
         * must then succeed, which ends the loop. */
        for (size_t n = 1; n <= total + 1; n = next_n(n, total + 1, all)) {
            memset(&fa, 0, sizeof fa);
            fa.fail_at = n;
            fa.persistent = persistent;
            run_result r = run_pipeline(&fa);
            tried++;
            if (!check_run(&fa, &r, mode) && ++reported > 10) {
                fprintf(stderr, "%s: more failures, stopping\n", mode);
                break;
            }
            if (fa.injected) failing++;
            if (r.ok && fa.injected == 0) {
                succeeded = 1;
                break;
            }
        }
        CHECK_MSG(succeeded || reported > 10, "%s: no run succeeded", mode);
        printf("%s: %zu allocations in a clean run, %zu values of N tried, %zu with an injected "
               "failure\n", mode, total, tried, failing);
    }
    free(example_text);
    example_text = NULL;
}

/* ------------------------------------------------------------------------ */
/* The CLI                                                                   */

static const char *cli(void)
{
    const char *p = getenv("SYMDYN_CLI");
    return p && p[0] && access(p, X_OK) == 0 ? p : NULL;
}

/* Runs a shell command; returns its exit status (-1 if it did not exit). */
static int sh(const char *cmd)
{
    int st = system(cmd);
    if (st == -1 || !WIFEXITED(st)) return -1;
    return WEXITSTATUS(st);
}

static size_t file_text(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    if (!f) return (size_t)-1;
    size_t n = fread(buf, 1, cap - 1, f);
    buf[n] = 0;
    fclose(f);
    return n;
}

TEST(cli_write_failure)
{
    const char *exe = cli();
    if (!exe) {
        printf("SYMDYN_CLI not set: CLI checks skipped\n");
        CHECK(getenv("SYMDYN_CLI") == NULL || !getenv("SYMDYN_CLI")[0]);
        return;
    }
    char cmd[2048], err[4096], tmpl[] = "/tmp/symdyn_fault_XXXXXX";
    char *dir = mkdtemp(tmpl);
    CHECK(dir != NULL);
    if (!dir) return;
    char errf[512], out[512];
    snprintf(errf, sizeof errf, "%s/err", dir);
    snprintf(out, sizeof out, "%s/out.h", dir);

    /* /dev/full: every write fails with ENOSPC. */
    if (access("/dev/full", W_OK) == 0) {
        snprintf(cmd, sizeof cmd, "'%s' c " EXAMPLE " -o /dev/full 2>'%s' >/dev/null", exe, errf);
        int rc = sh(cmd);
        CHECK_MSG(rc > 0, "symdyn c -o /dev/full exited with %d", rc);
        size_t n = file_text(errf, err, sizeof err);
        CHECK_MSG(n != (size_t)-1 && n > 0, "no error message for -o /dev/full");
        CHECK_MSG(strstr(err, "error") != NULL, "message without 'error': %s", err);
        /* The same through standard output. */
        snprintf(cmd, sizeof cmd, "'%s' c " EXAMPLE " >/dev/full 2>'%s'", exe, errf);
        rc = sh(cmd);
        CHECK_MSG(rc > 0, "symdyn c >/dev/full exited with %d", rc);
        n = file_text(errf, err, sizeof err);
        CHECK_MSG(n != (size_t)-1 && n > 0, "no error message for stdout on /dev/full");
    } else {
        printf("/dev/full missing: skipped\n");
    }

    /* An existing output file survives a run that fails: a model with an
     * error, and a derivation stopped by the node budget. */
    const char *keep = "previous contents\n";
    const char *bad_models[] = {"tests/hostile/unknown_symbol.sdm", NULL};
    for (int k = 0; k < 2; k++) {
        FILE *f = fopen(out, "wb");
        CHECK(f != NULL);
        if (!f) break;
        fputs(keep, f);
        fclose(f);
        if (k == 0 && bad_models[0] && access(bad_models[0], R_OK) == 0)
            snprintf(cmd, sizeof cmd, "'%s' c %s -o '%s' 2>'%s'", exe, bad_models[0], out, errf);
        else
            snprintf(cmd, sizeof cmd, "'%s' c --max-nodes 50 " EXAMPLE " -o '%s' 2>'%s'", exe,
                     out, errf);
        int rc = sh(cmd);
        CHECK_MSG(rc > 0, "failing run %d exited with %d", k, rc);
        char now[256];
        size_t n = file_text(out, now, sizeof now);
        CHECK_MSG(n != (size_t)-1 && strcmp(now, keep) == 0,
                  "failing run %d changed the existing output file: \"%s\"", k,
                  n == (size_t)-1 ? "(deleted)" : now);
        n = file_text(errf, err, sizeof err);
        CHECK_MSG(n != (size_t)-1 && n > 0, "failing run %d printed no message", k);
    }
    /* And a successful run replaces it. */
    snprintf(cmd, sizeof cmd, "'%s' c " EXAMPLE " -o '%s' 2>'%s'", exe, out, errf);
    CHECK_EQ_INT(sh(cmd), 0);
    char head[256];
    size_t n = file_text(out, head, sizeof head);
    CHECK(n != (size_t)-1 && strcmp(head, keep) != 0);

    CHECK_MSG(test_rmtree(dir) == 0, "cannot remove %s", dir);
}

int main(void)
{
    RUN(fail_nth_allocation);
    RUN(cli_write_failure);
    return TEST_REPORT();
}
