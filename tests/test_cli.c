/*
 * test_cli.c -- the symdyn tool as a user runs it (env SYMDYN_CLI): exit
 * codes, message formats, no partial output, atomic -o, /dev/full, stdin,
 * --help and --version.  Runs from the repository root (examples/).
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "symdyn/version.h"
#include "fixture.h"

static const char *cli;
static char tmpdir[512];
static char out_path[600], err_path[600];
static char *out_text, *err_text;
static char good_model[512];
static char bad_model[600];
static int bad_line;


static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f) == 0 ? 0 : -1;
}

/* Runs `symdyn ARGS` through the shell with stdout and stderr captured into
 * out_text / err_text (stdout to `to` instead when not NULL); returns the
 * exit code (-1 if it did not exit). */
static int run_to(const char *args, const char *to)
{
    char cmd[4096];
    int st;
    free(out_text);
    free(err_text);
    out_text = err_text = NULL;
    unlink(out_path); /* no stale capture when stdout goes elsewhere */
    snprintf(cmd, sizeof cmd, "'%s' %s >'%s' 2>'%s'", cli, args, to ? to : out_path, err_path);
    st = system(cmd);
    out_text = test_read_file(out_path, NULL);
    err_text = test_read_file(err_path, NULL);
    if (!out_text)
        out_text = calloc(1, 1);
    if (!err_text)
        err_text = calloc(1, 1);
    if (st == -1 || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st);
}

static int run(const char *args)
{
    return run_to(args, NULL);
}

static int starts_with(const char *s, const char *prefix)
{
    return s && strncmp(s, prefix, strlen(prefix)) == 0;
}

/* 1 if msg starts with "path:LINE:COL: error: " (LINE, COL positive); the
 * line number goes to *line. */
static int is_located_error(const char *msg, const char *path, int *line)
{
    const char *p;
    char *end;
    long l, c;
    if (!starts_with(msg, path) || msg[strlen(path)] != ':')
        return 0;
    p = msg + strlen(path) + 1;
    l = strtol(p, &end, 10);
    if (end == p || *end != ':' || l <= 0)
        return 0;
    p = end + 1;
    c = strtol(p, &end, 10);
    if (end == p || c <= 0)
        return 0;
    if (line)
        *line = (int)l;
    return starts_with(end, ": error: ");
}

/* Files in tmpdir whose name contains ".tmp." (leftover temporaries). */
static int count_temporaries(void)
{
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    int n = 0;
    if (!d)
        return -1;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp."))
            n++;
    closedir(d);
    return n;
}

static int find_good_model(void)
{
    static const char *const candidates[] = {
        "examples/lecture/pendulum.sdm", "examples/lecture/planar2.sdm",
        "examples/lecture/cart_spring.sdm"};
    char lecture[TEST_MAX_EXAMPLES][256];
    size_t i, n;
    for (i = 0; i < sizeof candidates / sizeof candidates[0]; i++)
        if (access(candidates[i], R_OK) == 0) {
            snprintf(good_model, sizeof good_model, "%s", candidates[i]);
            return 1;
        }
    n = test_lecture_examples(lecture, TEST_MAX_EXAMPLES);
    for (i = 0; i < n; i++)
        if (access(lecture[i], R_OK) == 0 && strlen(lecture[i]) < sizeof good_model) {
            snprintf(good_model, sizeof good_model, "%s", lecture[i]);
            return 1;
        }
    return 0;
}

/* A copy of the good model with a garbage line appended: the reader must
 * reject it at that line. */
static int make_bad_model(void)
{
    size_t len, i;
    char *text = test_read_file(good_model, &len), *bad;
    int lines = 0;
    if (!text)
        return 0;
    for (i = 0; i < len; i++)
        if (text[i] == '\n')
            lines++;
    if (len > 0 && text[len - 1] != '\n')
        lines++;
    bad = malloc(len + 64);
    if (!bad) {
        free(text);
        return 0;
    }
    memcpy(bad, text, len);
    if (len > 0 && text[len - 1] != '\n')
        bad[len++] = '\n';
    strcpy(bad + len, "@@@ this is not a model line\n");
    snprintf(bad_model, sizeof bad_model, "%s/bad.sdm", tmpdir);
    bad_line = lines + 1;
    i = (size_t)write_text(bad_model, bad);
    free(text);
    free(bad);
    return i == 0;
}

TEST(version_and_help)
{
    char args[256];
    static const char *const cmds[] = {"text", "latex", "c", "info", "check"};
    size_t i;
    CHECK_EQ_INT(run("--version"), 0);
    CHECK(starts_with(out_text, "symdyn " SD_VERSION_STRING));
    CHECK(strstr(out_text, "library " SD_VERSION_STRING) != NULL);
    CHECK_EQ_INT(run("--help"), 0);
    CHECK(starts_with(out_text, "usage: symdyn"));
    CHECK(err_text[0] == '\0');
    CHECK_EQ_INT(run("-h"), 0);
    CHECK(starts_with(out_text, "usage: symdyn"));
    for (i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        char want[64];
        snprintf(args, sizeof args, "%s --help", cmds[i]);
        snprintf(want, sizeof want, "usage: symdyn %s ", cmds[i]);
        CHECK_EQ_INT(run(args), 0);
        CHECK_MSG(starts_with(out_text, want), "%s", out_text);
        snprintf(args, sizeof args, "%s -h", cmds[i]);
        CHECK_EQ_INT(run(args), 0);
        CHECK(starts_with(out_text, want));
    }
    CHECK_EQ_INT(run("c --help"), 0);
    CHECK(strstr(out_text, "--prefix") && strstr(out_text, "--float") &&
          strstr(out_text, "-o"));
    /* --help on a full stdout is a write error, not success */
    if (access("/dev/full", W_OK) == 0)
        CHECK(run_to("--help", "/dev/full") != 0);
}

TEST(usage_errors)
{
    static const char *const bad[] = {
        "",                          /* no command */
        "frobnicate x.sdm",          /* unknown command */
        "--bogus",                   /* unknown option before the command */
        "text",                      /* no MODEL */
        "text a.sdm b.sdm",          /* two models */
        "text --float x.sdm",        /* option of another command */
        "latex --bogus x.sdm",       /* unknown option */
        "c --prefix 1abc x.sdm",     /* prefix not an identifier */
        "c x.sdm -o",                /* -o without a file */
        "info --max-nodes abc x.sdm", /* bad number */
        "c --max-inline-ops -1 x.sdm", /* bad budget */
        "info --max-inline-ops 5 x.sdm" /* an option of c only */
    };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CHECK_MSG(run(bad[i]) == 2, "'%s' did not exit 2", bad[i]);
        CHECK_MSG(out_text[0] == '\0', "'%s' printed to stdout", bad[i]);
        if (i > 0)
            CHECK_MSG(starts_with(err_text, "symdyn: error: "), "'%s': %s", bad[i], err_text);
    }
}

/* Every command's options come from one table (src/cli/args.c): each
 * command's help lists them, and the man page must name each one there
 * (as troff spells it, \-\-name). */
static const char *const all_cmds[] = {"text",  "latex",    "c",        "info",     "check",
                                       "verify", "base",    "identify", "simulate", "linearize"};

TEST(help_options_in_man_page)
{
    char *man = test_read_file("docs/symdyn.1", NULL);
    size_t i, nopts = 0;
    CHECK(man != NULL);
    for (i = 0; man && i < sizeof all_cmds / sizeof all_cmds[0]; i++) {
        char args[64];
        const char *line;
        snprintf(args, sizeof args, "%s --help", all_cmds[i]);
        CHECK_EQ_INT(run(args), 0);
        for (line = out_text; line && *line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
            const char *p = line + 2;
            char troff[128];
            size_t k = 0;
            if (strncmp(line, "  -", 3) != 0) continue;
            /* each name of the row: "-o, --output FILE" has two */
            while (*p == '-') {
                for (; (*p == '-' || (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9')) &&
                       k + 3 < sizeof troff;
                     p++) {
                    if (*p == '-') troff[k++] = '\\';
                    troff[k++] = *p;
                }
                troff[k] = '\0';
                CHECK_MSG(strstr(man, troff) != NULL, "docs/symdyn.1 does not name %s of '%s'",
                          troff, all_cmds[i]);
                nopts++;
                k = 0;
                if (p[0] == ',' && p[1] == ' ') p += 2;
            }
        }
    }
    CHECK(nopts > 60);
    free(man);
}

/* An unknown option, an option of another command and a missing value give
 * the same message, exit 2 and no output, whatever the command. */
TEST(same_option_errors_for_every_command)
{
    size_t i;
    for (i = 0; i < sizeof all_cmds / sizeof all_cmds[0]; i++) {
        const char *c = all_cmds[i];
        const char *foreign = strcmp(c, "c") == 0 ? "--latex" : "--prefix";
        char args[128], want[256];
        snprintf(args, sizeof args, "%s --bogus x.sdm", c);
        CHECK_EQ_INT(run(args), 2);
        snprintf(want, sizeof want,
                 "symdyn: error: unknown option '--bogus' for '%s'\nTry 'symdyn %s --help'.\n", c, c);
        CHECK_STR(err_text, want);
        CHECK(out_text[0] == '\0');
        snprintf(args, sizeof args, "%s %s=x x.sdm", c, foreign);
        CHECK_EQ_INT(run(args), 2);
        snprintf(want, sizeof want, "symdyn: error: option '%s' is not for '%s' (it is an option of %s)\n",
                 foreign, c, strcmp(c, "c") == 0 ? "base, linearize" : "c");
        CHECK_MSG(starts_with(err_text, want), "%s", err_text);
        CHECK(out_text[0] == '\0');
        snprintf(args, sizeof args, "%s x.sdm --max-nodes", c);
        CHECK_EQ_INT(run(args), 2);
        snprintf(want, sizeof want, "symdyn: error: --max-nodes needs a non-negative integer\n");
        CHECK_MSG(starts_with(err_text, want), "%s", err_text);
        snprintf(args, sizeof args, "%s", c);
        CHECK_EQ_INT(run(args), 2);
        CHECK_MSG(starts_with(err_text, "symdyn: error: missing MODEL"), "%s", err_text);
    }
    /* the value after '=' or in the next argument, -oFILE for -o */
    CHECK_EQ_INT(run("info --max-nodes=abc x.sdm"), 2);
    CHECK(starts_with(err_text, "symdyn: error: --max-nodes needs a non-negative integer\n"));
    CHECK_EQ_INT(run("c --float=1 x.sdm"), 2);
    CHECK(starts_with(err_text, "symdyn: error: --float takes no value\n"));
    CHECK_EQ_INT(run("info -ox.h x.sdm"), 2);
    CHECK(starts_with(err_text, "symdyn: error: option '-o' is not for 'info' (it is an option of c)\n"));
}

TEST(missing_file)
{
    CHECK_EQ_INT(run("text no/such/model.sdm"), 1);
    CHECK(out_text[0] == '\0');
    CHECK_MSG(starts_with(err_text, "no/such/model.sdm:") ||
                  starts_with(err_text, "symdyn: error: "),
              "%s", err_text);
    CHECK(strstr(err_text, "error") != NULL);
}

TEST(good_model_commands)
{
    char args[1024], *first;
    snprintf(args, sizeof args, "text %s", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "M[1,1] = ") != NULL);
    CHECK(strstr(out_text, "tau[1] = ") != NULL);
    first = strdup(out_text);
    CHECK_EQ_INT(run(args), 0);
    CHECK(first && strcmp(first, out_text) == 0); /* deterministic */
    /* the C locale is used whatever the environment says */
    snprintf(args, sizeof args, "text %s", good_model);
    {
        char lc[1100];
        snprintf(lc, sizeof lc, "%s", args);
        setenv("LC_ALL", "de_DE.UTF-8", 1);
        CHECK_EQ_INT(run(lc), 0);
        unsetenv("LC_ALL");
        CHECK(first && strcmp(first, out_text) == 0);
    }
    /* standard input gives the same result */
    snprintf(args, sizeof args, "text - < '%s'", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(first && strcmp(first, out_text) == 0);
    free(first);

    snprintf(args, sizeof args, "latex %s", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "bmatrix") != NULL);
    CHECK(strstr(out_text, "\\documentclass") == NULL);
    snprintf(args, sizeof args, "latex --standalone %s", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "\\documentclass") != NULL);

    snprintf(args, sizeof args, "c %s --prefix zzrobot", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "zzrobot_mass_matrix") != NULL);
    CHECK(strstr(out_text, "zzrobot_forward_dynamics") != NULL);
    snprintf(args, sizeof args, "c %s --prefix zzrobot --stats", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "zzrobot_mass_matrix") != NULL);
    CHECK(strstr(err_text, "mass_matrix") != NULL && strstr(err_text, "total") != NULL);
    /* the header's sincos kernel by default, <math.h> with --libm-trig */
    CHECK(strstr(out_text, "zzrobot_sincos(q[") != NULL);
    snprintf(args, sizeof args, "c %s --prefix zzrobot --libm-trig", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "zzrobot_mass_matrix") != NULL);
    CHECK(strstr(out_text, "sincos") == NULL && strstr(out_text, "= cos(q[") != NULL);

    snprintf(args, sizeof args, "info %s", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK(strstr(out_text, "coordinates (") != NULL);
    CHECK(strstr(out_text, "parameters (") != NULL);
    CHECK(strstr(out_text, "warnings:") != NULL);
    CHECK(strstr(out_text, "mass_matrix") != NULL);

    snprintf(args, sizeof args, "check %s", good_model);
    CHECK_EQ_INT(run(args), 0);
    CHECK_MSG(starts_with(out_text, "OK"), "%s%s", out_text, err_text);
}

TEST(bad_model_messages)
{
    char args[1024];
    int line = 0;
    static const char *const cmds[] = {"text", "latex", "c", "info", "check"};
    size_t i;
    for (i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        snprintf(args, sizeof args, "%s '%s'", cmds[i], bad_model);
        CHECK_EQ_INT(run(args), 1);
        CHECK(out_text[0] == '\0'); /* never partial output */
        CHECK_MSG(is_located_error(err_text, bad_model, &line), "%s", err_text);
        CHECK_EQ_INT(line, bad_line);
    }
    /* from stdin the path is "-" */
    snprintf(args, sizeof args, "text - < '%s'", bad_model);
    CHECK_EQ_INT(run(args), 1);
    CHECK(out_text[0] == '\0');
    CHECK_MSG(is_located_error(err_text, "-", &line), "%s", err_text);
}

TEST(node_budget)
{
    char args[1024];
    snprintf(args, sizeof args, "text --max-nodes 20 %s", good_model);
    CHECK_EQ_INT(run(args), 1);
    CHECK(out_text[0] == '\0');
    CHECK_MSG(strstr(err_text, "error: ") != NULL, "%s", err_text);
    snprintf(args, sizeof args, "text --max-nodes=0 %s", good_model);
    CHECK_EQ_INT(run(args), 0);
}

TEST(atomic_output)
{
    char target[700], args[2048], *content;
    struct stat st;
    snprintf(target, sizeof target, "%s/robot.h", tmpdir);
    CHECK(write_text(target, "OLD CONTENT\n") == 0);

    /* a failing run leaves the old file and no temporary */
    snprintf(args, sizeof args, "c '%s' -o '%s'", bad_model, target);
    CHECK_EQ_INT(run(args), 1);
    content = test_read_file(target, NULL);
    CHECK(content && strcmp(content, "OLD CONTENT\n") == 0);
    free(content);
    CHECK_EQ_INT(count_temporaries(), 0);
    snprintf(args, sizeof args, "c --max-nodes 20 %s -o '%s'", good_model, target);
    CHECK_EQ_INT(run(args), 1);
    content = test_read_file(target, NULL);
    CHECK(content && strcmp(content, "OLD CONTENT\n") == 0);
    free(content);
    CHECK_EQ_INT(count_temporaries(), 0);

    /* a directory that does not exist */
    snprintf(args, sizeof args, "c %s -o '%s/no/such/dir/x.h'", good_model, tmpdir);
    CHECK_EQ_INT(run(args), 1);
    CHECK(starts_with(err_text, "symdyn: error: "));

    /* success replaces it, prints nothing on stdout, leaves no temporary */
    snprintf(args, sizeof args, "c %s --prefix arm -o '%s'", good_model, target);
    CHECK_EQ_INT(run(args), 0);
    CHECK(out_text[0] == '\0');
    content = test_read_file(target, NULL);
    CHECK(content && strstr(content, "arm_mass_matrix") != NULL);
    free(content);
    CHECK_EQ_INT(count_temporaries(), 0);
    CHECK(stat(target, &st) == 0 && S_ISREG(st.st_mode));

    /* same bytes as the header on stdout */
    snprintf(args, sizeof args, "c %s --prefix arm", good_model);
    CHECK_EQ_INT(run(args), 0);
    content = test_read_file(target, NULL);
    CHECK(content && strcmp(content, out_text) == 0);
    free(content);
}

/* -o naming the input itself (issue 11, item 5): `symdyn c m.sdm -o m.sdm`
 * replaced the model by the header and exited 0.  Refused with a usage
 * error, also through a symbolic link, a hard link and "-" redirected from
 * the file; the model stays byte for byte. */
TEST(output_onto_input)
{
    char model[700], sym[700], hard[700], args[2048], *orig, *content;
    const char *outs[4];
    size_t i;
    orig = test_read_file(good_model, NULL);
    CHECK(orig != NULL);
    if (!orig)
        return;
    snprintf(model, sizeof model, "%s/self.sdm", tmpdir);
    snprintf(sym, sizeof sym, "%s/self_symlink.h", tmpdir);
    snprintf(hard, sizeof hard, "%s/self_hardlink.h", tmpdir);
    CHECK(write_text(model, orig) == 0);
    CHECK(symlink("self.sdm", sym) == 0);
    CHECK(link(model, hard) == 0);
    outs[0] = model;
    outs[1] = sym;
    outs[2] = hard;
    outs[3] = model;
    for (i = 0; i < 4; i++) {
        if (i < 3)
            snprintf(args, sizeof args, "c '%s' -o '%s'", model, outs[i]);
        else
            snprintf(args, sizeof args, "c - -o '%s' < '%s'", outs[i], model);
        CHECK_MSG(run(args) == 2, "%s: exit status not 2", args);
        CHECK_MSG(starts_with(err_text, "symdyn: error: ") && strstr(err_text, "is the input"),
                  "%s: %s", args, err_text);
        CHECK(out_text[0] == '\0');
        content = test_read_file(model, NULL);
        CHECK_MSG(content && strcmp(content, orig) == 0, "%s: the model changed", args);
        free(content);
        CHECK_EQ_INT(count_temporaries(), 0);
    }
    /* the input through a different path to the same file, and a copy with
     * the same contents, which is another file and so is written */
    snprintf(args, sizeof args, "text '%s/../%s/self.sdm' -o '%s'", tmpdir,
             strrchr(tmpdir, '/') + 1, model);
    CHECK_EQ_INT(run(args), 2);
    CHECK(write_text(hard, orig) == 0); /* still the same inode */
    unlink(hard);
    CHECK(write_text(hard, orig) == 0);
    snprintf(args, sizeof args, "c '%s' -o '%s'", model, hard);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    content = test_read_file(hard, NULL);
    CHECK(content && strstr(content, "_mass_matrix") != NULL);
    free(content);
    free(orig);
}

TEST(dev_full)
{
    char args[1024];
    if (access("/dev/full", W_OK) != 0) {
        CHECK(1); /* no /dev/full here: nothing to test */
        return;
    }
    snprintf(args, sizeof args, "c %s -o /dev/full", good_model);
    CHECK(run(args) != 0);
    CHECK(starts_with(err_text, "symdyn: error: "));
    snprintf(args, sizeof args, "text %s", good_model);
    CHECK(run_to(args, "/dev/full") != 0);
    CHECK(strstr(err_text, "error") != NULL);
}

TEST(urdf_input)
{
    static const char *const robots[] = {"../shared/robots/cartpole.urdf",
                                         "tests/data/cartpole.urdf"};
    char args[1024];
    size_t i;
    for (i = 0; i < sizeof robots / sizeof robots[0]; i++) {
        if (access(robots[i], R_OK) != 0)
            continue;
        snprintf(args, sizeof args, "info %s", robots[i]);
        CHECK_MSG(run(args) == 0, "%s", err_text);
        CHECK(strstr(out_text, "coordinates (2)") != NULL);
        snprintf(args, sizeof args, "info - < %s", robots[i]);
        CHECK_MSG(run(args) == 0, "%s", err_text);
        CHECK(strstr(out_text, "coordinates (2)") != NULL);
        return;
    }
    CHECK(1); /* no URDF file available */
}

/* Real robot files: non-physical inertia is a warning unless --strict; a
 * URDF named .xml is recognised; --gravity and --add change the model. */
TEST(foreign_options)
{
    const char *arm = "tests/urdf/sw_export_arm.xml", *cp = "examples/robots/cartpole.urdf";
    char add[700], args[2048];
    snprintf(add, sizeof add, "%s/payload.sdm", tmpdir);
    CHECK(write_text(add, "body payload frame pole mass 1/2 com 0, 0, 0.05 inertia 1e-3, 1e-3, 2e-3\n"
                          "motor cart_to_pole inertia 0.0001 ratio 100\n") == 0);
    snprintf(args, sizeof args, "info %s", arm);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    CHECK(strstr(out_text, "tests/urdf/sw_export_arm.xml:331:5: warning: inertia tensor of "
                           "'camera_link' has a negative principal moment") != NULL);
    snprintf(args, sizeof args, "info --strict %s", arm);
    CHECK(run(args) == 1);
    CHECK(strstr(err_text, ":331:5: warning: ") != NULL);
    CHECK(strstr(err_text, "symdyn: error: --strict: 2 warnings about the model") != NULL);
    CHECK(out_text[0] == 0);
    /* a model without warnings passes --strict */
    snprintf(args, sizeof args, "check --strict %s", good_model);
    CHECK_MSG(run(args) == 0, "%s", err_text);

    /* --gravity: the URDF's 9.81 along -z replaced */
    snprintf(args, sizeof args, "text %s", cp);
    CHECK(run(args) == 0);
    CHECK(strstr(out_text, "981") != NULL);
    snprintf(args, sizeof args, "text --gravity 0,0,-1.62 %s", cp);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    CHECK(strstr(out_text, "981") == NULL && strstr(out_text, "G[2] = -81/10*sin(cart_to_pole)") != NULL);
    snprintf(args, sizeof args, "check --gravity=0.5,-1,-9.7 %s", cp);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    {
        static const char *const bad[] = {"1,2", "1,2,3,4", "g,0,0", "1e999,0,0", ",,",
                                          "0,0,(1", "0;0;9.81", "0,0,q_dot"};
        size_t i;
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            snprintf(args, sizeof args, "info --gravity '%s' %s", bad[i], good_model);
            CHECK_MSG(run(args) == 2, "--gravity %s accepted", bad[i]);
            CHECK(starts_with(err_text, "symdyn: error: --gravity"));
        }
    }
    CHECK(run("info --gravity") == 2);

    /* --add: a payload on the pole and a motor on its joint */
    snprintf(args, sizeof args, "info --add %s %s", add, cp);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    CHECK(strstr(out_text, "parameters (0)") != NULL);
    snprintf(args, sizeof args, "check --add %s %s", add, cp);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    CHECK(write_text(add, "body payload frame nowhere mass 1\n") == 0);
    snprintf(args, sizeof args, "check --add %s %s", add, cp);
    CHECK(run(args) == 1);
    CHECK(starts_with(err_text, add) && strstr(err_text, ":1:") && strstr(err_text, "nowhere"));
    snprintf(args, sizeof args, "check --add %s/none.sdm %s", tmpdir, cp);
    CHECK(run(args) == 1);
    CHECK(strstr(err_text, "none.sdm:1:1: error: cannot read the file: No such file or directory") != NULL);
    /* the reason, in one format for both readers */
    snprintf(args, sizeof args, "info %s", tmpdir);
    CHECK(run(args) == 1);
    CHECK(strstr(err_text, ":1:1: error: cannot read the file: Is a directory") != NULL);
    snprintf(args, sizeof args, "info %s/x.sdm", good_model);
    CHECK(run(args) == 1);
    CHECK(strstr(err_text, "x.sdm:1:1: error: cannot read the file: Not a directory") != NULL);
    /* a file without read permission (root reads it all the same) */
    snprintf(add, sizeof add, "%s/unreadable.sdm", tmpdir);
    CHECK(write_text(add, "coord q\n") == 0 && chmod(add, 0) == 0);
    if (geteuid() != 0) {
        snprintf(args, sizeof args, "info %s", add);
        CHECK(run(args) == 1);
        CHECK_MSG(strstr(err_text, "unreadable.sdm:1:1: error: cannot read the file: Permission denied") != NULL,
                  "%s", err_text);
    }
    unlink(add);
    snprintf(add, sizeof add, "%s/payload.sdm", tmpdir);
    snprintf(args, sizeof args, "info %s/none.urdf", tmpdir);
    CHECK(run(args) == 1);
    CHECK(strstr(err_text, "none.urdf:1:1: error: cannot read the file: No such file or directory") != NULL);
    /* the node budget: the tool's option, not the library's function */
    snprintf(args, sizeof args, "info --max-nodes 50 %s", good_model);
    CHECK(run(args) == 1);
    CHECK(strstr(err_text, "(raise it with --max-nodes N, 0 for no limit)") != NULL &&
          strstr(err_text, "sd_ctx_set_node_budget") == NULL);
    unlink(add);
}

/* -o through a symlink writes the target; an -o name of 250 characters
 * works (the temporary name is short); a model of exactly 64 MiB is
 * accepted on standard input as it is from a file, one byte more is not. */
TEST(output_and_stdin_limits)
{
    char target[700], link_[700], longname[1000], big[700], args[3000];
    FILE *f;
    size_t i;
    struct stat st;
    snprintf(target, sizeof target, "%s/target.h", tmpdir);
    snprintf(link_, sizeof link_, "%s/link.h", tmpdir);
    CHECK(write_text(target, "old\n") == 0);
    CHECK(symlink("target.h", link_) == 0);
    snprintf(args, sizeof args, "c -o %s %s", link_, good_model);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    CHECK(lstat(link_, &st) == 0 && S_ISLNK(st.st_mode));
    free(out_text);
    out_text = test_read_file(target, NULL);
    CHECK(out_text && strstr(out_text, "generated by symdyn") != NULL);
    unlink(link_);
    unlink(target);

    i = (size_t)snprintf(longname, sizeof longname, "%s/", tmpdir);
    memset(longname + i, 'a', 250);
    strcpy(longname + i + 250, ".h");
    snprintf(args, sizeof args, "c -o %s %s", longname, good_model);
    CHECK_MSG(run(args) == 0, "%s", err_text);
    CHECK(access(longname, R_OK) == 0);
    unlink(longname);

    snprintf(big, sizeof big, "%s/big.sdm", tmpdir);
    f = fopen(big, "wb");
    CHECK(f != NULL);
    if (f) {
        static char line[1024];
        size_t total = (size_t)64 << 20, n = 0;
        const char *head = "coord q\npoint p mass 1 at cos(q), sin(q), 0\n";
        fputs(head, f);
        n = strlen(head);
        memset(line, 'x', sizeof line);
        line[0] = '#';
        line[sizeof line - 1] = '\n';
        while (n + sizeof line <= total) {
            fwrite(line, 1, sizeof line, f);
            n += sizeof line;
        }
        for (; n + 1 < total; n++) fputc(n == total - 2 ? '#' : ' ', f);
        fputc('\n', f);
        fclose(f);
        CHECK(stat(big, &st) == 0 && (size_t)st.st_size == total);
        snprintf(args, sizeof args, "check %s", big);
        CHECK_MSG(run(args) == 0, "file: %s", err_text);
        snprintf(args, sizeof args, "check - < %s", big);
        CHECK_MSG(run(args) == 0, "stdin: %s", err_text);
        f = fopen(big, "ab");
        if (f) {
            fputc('\n', f);
            fclose(f);
        }
        snprintf(args, sizeof args, "check - < %s", big);
        CHECK(run(args) == 1);
        CHECK(strstr(err_text, "larger than 67108864 bytes") != NULL);
        unlink(big);
    }
}

int main(void)
{
    const char *base = getenv("SYMDYN_BUILD_DIR");
    int rc;
    cli = getenv("SYMDYN_CLI");
    if (!cli || access(cli, X_OK) != 0) {
        fprintf(stderr, "test_cli: SYMDYN_CLI must name the built symdyn tool\n");
        return 1;
    }
    snprintf(tmpdir, sizeof tmpdir, "%s/test_cli.XXXXXX", base ? base : "/tmp");
    if (!mkdtemp(tmpdir)) {
        fprintf(stderr, "test_cli: cannot create %s\n", tmpdir);
        return 1;
    }
    snprintf(out_path, sizeof out_path, "%s/stdout", tmpdir);
    snprintf(err_path, sizeof err_path, "%s/stderr", tmpdir);

    RUN(version_and_help);
    RUN(usage_errors);
    RUN(help_options_in_man_page);
    RUN(same_option_errors_for_every_command);
    RUN(missing_file);
    if (find_good_model() && make_bad_model()) {
        RUN(good_model_commands);
        RUN(bad_model_messages);
        RUN(node_budget);
        RUN(atomic_output);
        RUN(output_onto_input);
        RUN(dev_full);
        RUN(foreign_options);
        RUN(output_and_stdin_limits);
    } else {
        fprintf(stderr, "test_cli: no model in examples/lecture/\n");
        test_failed_tests++;
    }
    RUN(urdf_input);
    rc = TEST_REPORT();
    free(out_text);
    free(err_text);
    if (test_rmtree(tmpdir) != 0) {
        fprintf(stderr, "test_cli: cannot remove %s\n", tmpdir);
        rc = 1;
    }
    return rc;
}
