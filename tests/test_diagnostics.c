/* tests/test_diagnostics.c -- what a user reads when a model goes beyond
 * what symdyn can represent (issue 13, diagnostics and limits):
 *   - a parameter default or constant outside the float range of a float
 *     header is an error at its statement, not a silent inf;
 *   - names longer than their limit are errors that name the limit (they
 *     were cut without a word), and the limit of prefixes is that of names,
 *     so text, info and c accept and refuse the same model names;
 *   - a message longer than the context's buffer keeps its reason: the
 *     middle of its longest words (paths, names) goes instead;
 *   - a parameter never reads as a label of the LaTeX listing (M12 and the
 *     entry M_{12}).
 * The positioned derivation errors and the tiny masses are cases of the
 * hostile catalogue (test_hostile.c). */
#include "fixture.h"

/* The error of reading and deriving src and generating its header (float
 * if asked): "" when all went through.  The text lives until the next call. */
static const char *error_of(const char *path, const char *src, int use_float, const char *prefix)
{
    static char msg[2048];
    test_fixture f;
    sd_codegen_opts o;
    memset(&o, 0, sizeof o);
    o.use_float = use_float;
    o.prefix = prefix;
    msg[0] = '\0';
    memset(&f, 0, sizeof f);
    f.ctx = sd_ctx_new(NULL, NULL);
    sd_buf_init(&f.b, f.ctx);
    f.m = sd_model_read(f.ctx, path, src, strlen(src));
    f.d = f.m ? sd_model_derive(f.m, NULL) : NULL;
    if (!f.d || sd_codegen_c(f.d, &o, &f.b) != SD_OK)
        snprintf(msg, sizeof msg, "%s", sd_ctx_errmsg(f.ctx));
    test_fixture_close(&f);
    return msg;
}

static void expect_error(const char *src, int use_float, const char *want)
{
    const char *got = error_of("t.sdm", src, use_float, NULL);
    CHECK_MSG(strstr(got, want) != NULL, "want '%s' in '%s' from:\n%s", want, got, src);
}

TEST(float_range)
{
    const char *pre = "coord q\npoint p mass 1 at q, 0, 0\n";
    char src[256];
    /* the position of the parameter / constant, and the value */
    expect_error("coord q\nparam k = 1e39\npoint p mass 1 at q, 0, 0\npotential k*q^2\n", 1,
                 "t.sdm:2:1: error: parameter 'k' = 1e+39 is outside the range of float");
    expect_error("coord q\nconst k = -1e39\npoint p mass 1 at q, 0, 0\npotential k*q^2\n", 1,
                 "t.sdm:2:1: error: constant 'k' = -1e+39 is outside the range of float");
    /* a constant that only the derivation makes is named by its value */
    snprintf(src, sizeof src, "%spotential 1e39*q^2\n", pre);
    expect_error(src, 1, "the constant 2e+39 is outside the range of float");
    /* double headers hold them; the largest float is fine in a float one */
    CHECK(strcmp(error_of("t.sdm", src, 0, NULL), "") == 0);
    snprintf(src, sizeof src, "%sparam k = 3.4e38\npotential k*q\n", pre);
    CHECK(strcmp(error_of("t.sdm", src, 1, NULL), "") == 0);
}

TEST(name_limits)
{
    char name[300], src[700];
    memset(name, 'a', sizeof name);
    /* 256 characters: one more than names may have */
    snprintf(src, sizeof src, "coord q\nparam %.256s\npoint p mass 1 at q, 0, 0\n", name);
    expect_error(src, 0, "t.sdm:2:7: error: name 'aaaa");
    expect_error(src, 0, "is 256 characters long: the limit of names is 255");
    snprintf(src, sizeof src, "coord %.251s\n", name);
    expect_error(src, 0, "is 251 characters long: the limit is 250");
    snprintf(src, sizeof src, "model %.256s\ncoord q\npoint p mass 1 at q, 0, 0\n", name);
    expect_error(src, 0, "the limit of names is 255");
    /* 65 coordinates in one statement */
    {
        size_t n = (size_t)snprintf(src, sizeof src, "coord");
        for (int k = 0; k < 65; k++) n += (size_t)snprintf(src + n, sizeof src - n, " q%d", k);
        snprintf(src + n, sizeof src - n, "\n");
        expect_error(src, 0, "too many coordinates in one statement (the limit is 64");
    }
}

/* A model name of 255 characters (the limit) is a prefix of 255: text,
 * info (the operation counts build the header's functions) and c all take
 * it; a --prefix of 256 is refused with the limit. */
TEST(prefix_limit)
{
    char name[300], src[400], prefix[300];
    test_fixture f;
    sd_function_stats st[SD_CODEGEN_NFUNCS];
    sd_codegen_opts o;
    memset(name, 'm', sizeof name);
    snprintf(src, sizeof src, "model %.255s\ncoord q\npoint p mass 1 at q, 0, 0\n", name);
    CHECK(test_fixture_open(&f, "t.sdm", src, 1));
    memset(&o, 0, sizeof o);
    CHECK(f.d && sd_emit_text(f.d, &f.b) == SD_OK);
    CHECK(f.d && sd_codegen_stats(f.d, &o, st) == SD_OK);
    CHECK_MSG(f.d && sd_codegen_c(f.d, &o, &f.b) == SD_OK, "%s", sd_ctx_errmsg(f.ctx));
    memset(prefix, 'p', 256);
    prefix[256] = '\0';
    o.prefix = prefix;
    CHECK(f.d && sd_codegen_c(f.d, &o, &f.b) != SD_OK);
    CHECK_MSG(strstr(sd_ctx_errmsg(f.ctx), "longer than 255 characters (the limit of names)"),
              "%s", sd_ctx_errmsg(f.ctx));
    test_fixture_close(&f);
}

/* A path of 900 characters and a name of 250 made 1,180 bytes: the message
 * was cut at 512, in the middle of the path, and the reason was gone. */
TEST(long_messages_keep_the_reason)
{
    static char path[3100], src[700];
    char name[251];
    const char *msg;
    memset(name, 'n', 250);
    name[250] = '\0';
    for (size_t len = 900; len <= 3000; len += 2100) {
        memset(path, 'd', len);
        memcpy(path + len - 4, ".sdm", 5);
        snprintf(src, sizeof src, "coord q\nparam %s\nparam %s\n", name, name);
        msg = error_of(path, src, 0, NULL);
        CHECK_MSG(strlen(msg) < 1024, "%zu bytes", strlen(msg));
        /* the reason and the name whole, the path's both ends */
        CHECK_MSG(strstr(msg, ":3:7: error: duplicate name '") != NULL, "%s", msg);
        CHECK(strstr(msg, name) != NULL);
        CHECK(strncmp(msg, "dddddddd", 8) == 0);
        CHECK(strstr(msg, "...") != NULL && strstr(msg, "dddd.sdm:3:7:") != NULL);
    }
    /* what fits stays as it is */
    memset(path, 'd', 300);
    memcpy(path + 296, ".sdm", 5);
    msg = error_of(path, src, 0, NULL);
    CHECK(strstr(msg, "...") == NULL && strstr(msg, name) != NULL);
    CHECK(strncmp(msg, path, 300) == 0);
}

/* A parameter M12 printed M_{12}, the label of the entry (1,2) of M.  The
 * entry labels go bold where a name prints in their shape, and stay as they
 * are otherwise. */
TEST(names_are_not_labels)
{
    const char *src = "coord q1 q2\nparam M12 = 2, T = 1, l = 1\ngravity 0, -9.81, 0\n"
                      "frame f1 : rotz(q1) transx(l)\nframe f2 parent f1 : rotz(q2) transx(l)\n"
                      "body b1 frame f1 mass M12 com 0.3, 0.1, 0 inertia 0.1, 0.2, 0.3\n"
                      "body b2 frame f2 mass T com 0.2, 0, 0 inertia 0.1, 0.2, 0.3\n";
    test_fixture f;
    const char *t;
    CHECK(test_fixture_open(&f, "t.sdm", src, 1));
    CHECK(f.d && sd_emit_latex(f.d, NULL, &f.b) == SD_OK);
    t = f.b.data ? f.b.data : "";
    CHECK(strstr(t, "\\mathbf{M}_{12} &= ") != NULL);
    CHECK(strstr(t, "\\mathbf{M}(q) = ") != NULL);
    CHECK(strstr(t, "\nT &= ") != NULL); /* a row label, not an entry's */
    CHECK(strstr(t, "\nM_{12} &=") == NULL);
    CHECK(strstr(t, "\nC(q,\\dot{q}) = ") != NULL); /* no name takes C */
    test_fixture_close(&f);
}

int main(void)
{
    RUN(float_range);
    RUN(name_limits);
    RUN(prefix_limit);
    RUN(long_messages_keep_the_reason);
    RUN(names_are_not_labels);
    return TEST_REPORT();
}
