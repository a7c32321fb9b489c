/* tests/test_fuzz_regressions.c -- replays every saved fuzz input (the seed
 * corpora fuzz/corpus/<harness>/ and the crash reproducers
 * fuzz/regressions/<harness>/) through the harnesses' own entry points
 * (fuzz/fuzz_targets.h), without libFuzzer.  Under the sanitizer build
 * (-DSYMDYN_SANITIZE=ON) a memory error or leak aborts the test; otherwise it
 * checks that nothing crashes and that no wrong result is detected.
 * Files named open-* reproduce reported defects that are not fixed yet and
 * are skipped unless SYMDYN_FUZZ_OPEN=1 (rename them when fixed).
 * Run from the repository root (ctest does). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "test.h"
#include "../fuzz/fuzz_targets.h"

typedef int (*fuzz_fn)(const uint8_t *, size_t);

/* seeds: the corpora the harness is run with (fuzz_pipeline is seeded with
 * the model, DH and URDF corpora; its own folder holds only reproducers). */
static const struct harness {
    const char *name;
    fuzz_fn fn;
    const char *seeds[3];
} harnesses[] = {
    {"parse", fuzz_parse_one, {"parse"}},
    {"roundtrip", fuzz_roundtrip_one, {"roundtrip"}},
    {"model", fuzz_model_one, {"model"}},
    {"dh", fuzz_dh_one, {"dh"}},
    {"urdf", fuzz_urdf_one, {"urdf"}},
    {"pipeline", fuzz_pipeline_one, {"model", "dh", "urdf"}},
    {"verify", fuzz_verify_one, {"verify"}},
    {"csv", fuzz_csv_one, {"csv"}},
};

static int files_replayed, files_open, run_open;

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}


/* Replays the regular files of dir in name order; a missing directory is
 * fine (no crash found yet for that harness). */
static void replay_dir(const char *dir, fuzz_fn fn)
{
    DIR *dp = opendir(dir);
    if (!dp) return;
    char **names = NULL;
    size_t n = 0, cap = 0;
    struct dirent *de;
    while ((de = readdir(dp)) != NULL) {
        if (de->d_name[0] == '.') continue;
        /* open-*: a reproducer of a reported, still unfixed defect; it would
         * abort the sanitizer build, so it runs only on request. */
        if (strncmp(de->d_name, "open-", 5) == 0 && !run_open) {
            files_open++;
            continue;
        }
        if (n == cap) {
            cap = cap ? cap * 2 : 64;
            char **nn = realloc(names, cap * sizeof *names);
            if (!nn) break;
            names = nn;
        }
        size_t len = strlen(dir) + strlen(de->d_name) + 2;
        names[n] = malloc(len);
        if (!names[n]) break;
        snprintf(names[n], len, "%s/%s", dir, de->d_name);
        n++;
    }
    closedir(dp);
    if (n > 1) qsort(names, n, sizeof *names, cmp_str);
    for (size_t i = 0; i < n; i++) {
        struct stat st;
        if (stat(names[i], &st) == 0 && S_ISREG(st.st_mode)) {
            size_t len = 0;
            unsigned char *data = (unsigned char *)test_read_file(names[i], &len);
            CHECK_MSG(data != NULL, "cannot read %s", names[i]);
            if (data) {
                int bad = fn(data, len);
                CHECK_MSG(bad == 0, "%s: the harness detected a wrong result", names[i]);
                files_replayed++;
                free(data);
            }
        }
        free(names[i]);
    }
    free(names);
}

TEST(replay_all)
{
    char dir[256];
    for (size_t h = 0; h < sizeof harnesses / sizeof harnesses[0]; h++) {
        for (size_t k = 0; k < 3 && harnesses[h].seeds[k]; k++) {
            snprintf(dir, sizeof dir, "fuzz/corpus/%s", harnesses[h].seeds[k]);
            replay_dir(dir, harnesses[h].fn);
        }
        snprintf(dir, sizeof dir, "fuzz/regressions/%s", harnesses[h].name);
        replay_dir(dir, harnesses[h].fn);
    }
    /* The seed corpora are part of the tree: finding none means the test
     * runs from the wrong directory and would pass vacuously. */
    CHECK_MSG(files_replayed > 0, "no fuzz inputs found (run from the repository root)");
    printf("replayed %d fuzz inputs\n", files_replayed);
    if (files_open)
        printf("skipped %d open-* reproducers of known, unfixed defects (SYMDYN_FUZZ_OPEN=1 runs "
               "them)\n", files_open);
}

/* The entry points themselves must be able to report a wrong result, or the
 * replay above could never fail: an empty input is a parse error with a
 * message (0), and the roundtrip of a plain symbol is exact (0). */
TEST(entry_points_sane)
{
    CHECK_EQ_INT(fuzz_parse_one((const uint8_t *)"", 0), 0);
    CHECK_EQ_INT(fuzz_roundtrip_one((const uint8_t *)"x+1", 3), 0);
    CHECK_EQ_INT(fuzz_parse_one((const uint8_t *)"sin(x)^2", 8), 0);
    CHECK_EQ_INT(fuzz_verify_one((const uint8_t *)"", 0), 0);
    {
        const char *hand = "G_2 = m_2 g l \\cos\\theta_2";
        CHECK_EQ_INT(fuzz_verify_one((const uint8_t *)hand, strlen(hand)), 0);
    }
}

int main(void)
{
    const char *env = getenv("SYMDYN_FUZZ_OPEN");
    run_open = env && env[0] == '1';
    RUN(entry_points_sane);
    RUN(replay_all);
    return TEST_REPORT();
}
