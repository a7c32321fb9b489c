/*
 * tests/test_urdf.c -- the XML reader (src/import/xml.h) and the URDF
 * importer's errors, each with its exact "path:line:col: error: " prefix.
 */
#include <stdlib.h>

#include "import/xml.h"
#include "symdyn/symdyn.h"
#include "test.h"

/* Reads text as URDF "t.urdf"; expects failure with a message starting
 * with "t.urdf:<line>:<col>: error: " and containing `part`. */
static void expect_error(const char *text, size_t len, int line, int col, const char *part)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read_urdf(ctx, "t.urdf", text, len);
    char prefix[64];
    const char *msg = sd_ctx_errmsg(ctx);
    int l = 0, c = 0;
    snprintf(prefix, sizeof prefix, "t.urdf:%d:%d: error: ", line, col);
    CHECK(m == NULL);
    CHECK_MSG(strncmp(msg, prefix, strlen(prefix)) == 0, "expected '%s...', got '%s'", prefix, msg);
    CHECK_MSG(strstr(msg, part) != NULL, "'%s' not in '%s'", part, msg);
    sd_ctx_error_pos(ctx, &l, &c);
    CHECK_EQ_INT(l, line);
    CHECK_EQ_INT(c, col);
    sd_model_free(m);
    sd_ctx_free(ctx);
}
#define ERR(text, line, col, part) expect_error(text, strlen(text), line, col, part)

#define HEAD "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n" /* lines 1-3 */

TEST(test_xml_errors)
{
    ERR("<robot name=\"r\">\n  <link name=\"a\">\n</robot>", 3, 1,
        "closing tag </robot> does not match <link> opened at 2:3");
    ERR("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [\n<!ENTITY x \"y\">\n]>\n<robot name=\"r\"/>",
        2, 1, "DOCTYPE and ENTITY declarations are not supported");
    ERR("<!ENTITY x \"y\">", 1, 1, "not supported");
    ERR("<robot name=\"a&foo;\"/>", 1, 15, "unknown entity '&foo;'");
    ERR("<robot name=\"a&amp\"/>", 1, 15, "unterminated entity reference");
    ERR("<robot name=\"&#0;\"/>", 1, 14, "invalid character reference");
    ERR("<robot name=\"&#xD800;\"/>", 1, 14, "invalid character reference");
    ERR("<robot name=\"&#99999999999;\"/>", 1, 14, "invalid character reference");
    ERR("<robot>\n  text &bad; here\n</robot>", 2, 8, "unknown entity");
    ERR("<robot name=\"r\" name=\"s\"/>", 1, 17, "duplicate attribute 'name'");
    ERR("<robot name=\"r\"", 1, 1, "unterminated start tag");
    ERR("<robot name=\"r/>", 1, 13, "unterminated attribute value");
    ERR("<robot name=r/>", 1, 13, "expected a quoted attribute value");
    ERR("<robot name=\"a<b\"/>", 1, 15, "'<' in an attribute value");
    ERR("<robot name=\"r\"/>\n<robot/>", 2, 1, "content after the root element");
    ERR("<robot name=\"r\"/>\nxyz", 2, 1, "text after the root element");
    ERR("hello<robot/>", 1, 1, "text before the root element");
    ERR("<robot>\n<!-- never closed", 2, 1, "unterminated comment");
    ERR("<robot>", 1, 8, "end of file inside <robot> opened at 1:1");
    ERR("</robot>", 1, 1, "without an open element");
    ERR("", 1, 1, "no root element");
    ERR("<1robot/>", 1, 2, "expected an element name");
    ERR("<robot a=\"1\"b=\"2\"/>", 1, 13, "expected whitespace");
    ERR("<![CDATA[x]]><robot/>", 1, 1, "CDATA section outside the root element");
    ERR("<!ELEMENT robot ANY>", 1, 1, "unsupported markup declaration");
    ERR("<robot>\r\n<link>\r\n</robot>", 3, 1, "does not match");   /* CR LF is one line end */
    ERR("<robot>\r<link>\r</robot>", 3, 1, "does not match");       /* so is a lone CR */
    {
        static const char nul[] = "<robot>\0</robot>";
        expect_error(nul, sizeof nul - 1, 1, 8, "NUL byte");
    }
    { /* depth limit: the 65th nested element */
        char buf[65 * 3 + 1];
        for (int i = 0; i < 65; i++) memcpy(buf + 3 * i, "<a>", 3);
        buf[65 * 3] = 0;
        ERR(buf, 1, 3 * 64 + 1, "nested deeper than 64");
    }
    { /* attribute count limit: the 65th attribute */
        char buf[2000];
        size_t o = 0;
        int col65 = 0;
        o += (size_t)snprintf(buf + o, sizeof buf - o, "<robot");
        for (int i = 0; i < 65; i++) {
            if (i == 64) col65 = (int)o + 2;
            o += (size_t)snprintf(buf + o, sizeof buf - o, " a%02d=\"\"", i);
        }
        snprintf(buf + o, sizeof buf - o, "/>");
        ERR(buf, 1, col65, "more than 64 attributes");
    }
    { /* size limit */
        size_t n = SD_XML_MAX_SIZE + 1;
        char *big = malloc(n);
        memset(big, ' ', n);
        memcpy(big, "<robot/>", 8);
        expect_error(big, n, 1, 1, "input larger than");
        free(big);
    }
}

TEST(test_xml_accepts)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd__xml_doc d;
    const char *text = "\xEF\xBB\xBF<?xml version='1.0'?>\n<!-- c -->\n<?pi x?>"
                       "<r a='x&amp;y&lt;&gt;&quot;&apos;&#65;&#x42;&#xe9;' b=\"1\n2\">"
                       "<![CDATA[<not> &an element]]>text &amp; more<c/><d k='v'></d ><c/></r>\n";
    const sd__xml_attr *a;
    size_t c;
    CHECK(sd__xml_parse(ctx, "x.xml", text, strlen(text), &d) == SD_OK);
    CHECK_STR(sd_ctx_errmsg(ctx), "");
    CHECK_EQ_INT(d.nelems, 4);
    CHECK_STR(d.elems[0].name, "r");
    CHECK_EQ_INT(d.elems[0].line, 3);
    CHECK_EQ_INT(d.elems[0].col, 9);
    a = sd__xml_attr_get(&d, 0, "a");
    CHECK(a != NULL);
    if (a) {
        CHECK_STR(a->value, "x&y<>\"'AB\xC3\xA9");
        CHECK_EQ_INT(a->vline, 3);
        CHECK_EQ_INT(a->vcol, 15);
    }
    a = sd__xml_attr_get(&d, 0, "b");
    CHECK(a != NULL && strcmp(a->value, "1 2") == 0); /* normalised white space */
    CHECK(sd__xml_attr_get(&d, 0, "zz") == NULL);
    c = sd__xml_child(&d, 0, "c");
    CHECK(c != SD_XML_NONE);
    CHECK(sd__xml_next(&d, c, "c") != SD_XML_NONE);
    CHECK(sd__xml_next(&d, c, "c") != c);
    CHECK(sd__xml_child(&d, 0, "d") != SD_XML_NONE);
    CHECK(sd__xml_child(&d, 0, "e") == SD_XML_NONE);
    CHECK_EQ_INT(d.elems[sd__xml_child(&d, 0, "d")].parent, 0);
    sd__xml_free(&d);
    sd__xml_free(&d); /* twice is harmless */
    sd_ctx_free(ctx);
}

TEST(test_urdf_errors)
{
    ERR("<robot name=\"r\"/>", 1, 1, "robot has no links");
    ERR("<model name=\"r\"><link name=\"a\"/></model>", 1, 1, "expected <robot>");
    ERR("<robot name=\"r\">\n <link/>\n</robot>", 2, 2, "<link> needs the attribute 'name'");
    ERR(HEAD "<joint name=\"j\" type=\"ball\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>",
        4, 23, "unknown joint type 'ball'");
    ERR(HEAD "<joint name=\"j\" type=\"floating\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>",
        4, 23, "not supported");
    ERR(HEAD "<joint type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>", 4, 1,
        "<joint> needs the attribute 'name'");
    ERR(HEAD "<joint name=\"j\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>", 4, 1,
        "<joint> needs the attribute 'type'");
    ERR(HEAD "<link name=\"a\"/>\n</robot>", 4, 1, "duplicate link 'a' (first at 2:1)");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
             "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>",
        5, 1, "duplicate joint 'j' (first at 4:1)");
    ERR(HEAD "<link name=\"c\"/>\n"
             "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n"
             "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n</robot>",
        6, 62, "link 'c' has two parents (joint 'j1' at 5:1 and joint 'j2')");
    ERR(HEAD "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
             "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>",
        4, 1, "no root link: the joints form a cycle");
    ERR(HEAD "<link name=\"c\"/>\n"
             "<joint name=\"j1\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
             "<joint name=\"j2\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>\n</robot>",
        5, 1, "joint 'j1' is part of a cycle");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"b\"/><child link=\"b\"/></joint>\n</robot>",
        4, 61, "connects link 'b' to itself");
    ERR(HEAD "</robot>", 3, 1, "link 'b' has no parent joint, but 'a' (at 2:1) is already the root");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"zz\"/><child link=\"b\"/></joint>\n</robot>",
        4, 44, "joint 'j' names the missing link 'zz'");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"zz\"/></joint>\n</robot>",
        4, 61, "names the missing link 'zz'");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><child link=\"b\"/></joint>\n</robot>", 4, 1,
        "needs a <parent link=");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent/><child link=\"b\"/></joint>\n</robot>", 4, 30,
        "<parent> needs the attribute 'link'");
    ERR(HEAD "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<axis xyz=\"0 0 0\"/></joint>\n</robot>",
        5, 12, "the axis of joint 'j' has length zero");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<origin xyz=\"1.2.3 0 0\"/></joint>\n</robot>",
        5, 14, "attribute 'xyz' must be 3 numbers, not '1.2.3 0 0'");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<origin xyz=\"1 2\"/></joint>\n</robot>",
        5, 14, "must be 3 numbers");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<origin rpy=\"0 0 1e999\"/></joint>\n</robot>",
        5, 14, "must be 3 numbers");
    ERR(HEAD "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<origin xyz=\"1 2 3\"/><origin/></joint>\n</robot>",
        5, 22, "second <origin> in <joint> (first at 5:1)");
    ERR("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n"
        "<joint name=\"a-b\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
        "<joint name=\"a.b\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/></joint>\n</robot>",
        6, 1, "joint names 'a.b' and 'a-b' (at 5:1) both become the identifier 'a_b'");
    ERR("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n"
        "<joint name=\"x\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
        "<joint name=\"x_dot\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/></joint>\n</robot>",
        6, 1, "duplicate name 'x_dot'");
    ERR(HEAD "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<mimic joint=\"nope\"/></joint>\n</robot>",
        5, 15, "mimic of the missing joint 'nope'");
    ERR("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n"
        "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><mimic joint=\"j2\"/></joint>\n"
        "<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/><mimic joint=\"j1\"/></joint>\n</robot>",
        5, 1, "joint 'j1' is part of a cycle of <mimic> joints");
    ERR(HEAD "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<mimic/></joint>\n</robot>",
        5, 1, "<mimic> needs the attribute 'joint'");
    ERR("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">\n<inertial><mass value=\"1\"/></inertial>\n"
        "</link>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>",
        4, 1, "needs <mass> and <inertia>");
    ERR("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">\n<inertial><mass value=\"-1\"/>"
        "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n"
        "</link>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>",
        4, 24, "negative mass of link 'b'");
    ERR("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">\n<inertial><mass value=\"1\"/>"
        "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\"/></inertial>\n"
        "</link>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>",
        4, 28, "<inertia> needs the attribute 'izz'");
    ERR(HEAD "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n"
             "<dynamics damping=\"-1\"/></joint>\n</robot>",
        5, 1, "negative damping or friction");
}

/* A tiny but nonzero axis is an axis (its squared length underflows). */
TEST(test_urdf_tiny_axis)
{
    static const char text[] =
        "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"><inertial><origin xyz=\"0 0.5 0\"/>"
        "<mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>"
        "</inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/>"
        "<child link=\"b\"/><axis xyz=\"1e-200 0 0\"/></joint>\n</robot>\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read_urdf(ctx, "t.urdf", text, strlen(text));
    sd_dynamics *d;
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    d = m ? sd_model_derive(m, NULL) : NULL;
    /* about x: M = Ixx + m r^2 = 1 + 2 * 0.25 */
    CHECK(d && sd_expr_is_number(d->M[0]) && sd_expr_number_to_double(d->M[0]) == 1.5);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* What is imported: names, kinds, snapping of pi/2, reserved-word mangling. */
TEST(test_urdf_import)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    const char *text =
        "<robot name=\"my robot\">\n"
        " <link name=\"world\"/>\n"
        " <link name=\"l1\"><inertial><origin xyz=\".5 0 0\"/><mass value=\"2\"/>"
        "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"
        "<visual><geometry><mesh filename=\"x.stl\"/></geometry></visual></link>\n"
        " <link name=\"l2\"/>\n"
        " <joint name=\"mass\" type=\"continuous\"><parent link=\"world\"/><child link=\"l1\"/>"
        "<origin rpy=\"1.57079632679 0 0\"/><axis xyz=\"0 0 1\"/></joint>\n"
        " <joint name=\"2nd joint\" type=\"prismatic\"><parent link=\"l1\"/><child link=\"l2\"/></joint>\n"
        " <gazebo><anything/></gazebo><transmission name=\"t\"/>\n"
        "</robot>\n";
    sd_model *m = sd_model_read_urdf(ctx, "t.urdf", text, strlen(text));
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    if (m) {
        sd_dynamics *d;
        CHECK_STR(sd_model_name(m), "my_robot");
        CHECK_EQ_INT(sd_model_ncoords(m), 2);
        CHECK_STR(sd_expr_name(sd_model_q(m, 0)), "mass_");
        CHECK_STR(sd_expr_name(sd_model_q(m, 1)), "_2nd_joint");
        CHECK(sd_model_coord_kind(m, 0) == SD_REVOLUTE);
        CHECK(sd_model_coord_kind(m, 1) == SD_PRISMATIC);
        CHECK(sd_model_find_frame(m, "world_") < 0); /* the root is the world frame */
        CHECK(sd_model_find_frame(m, "l1") >= 0);
        d = sd_model_derive(m, NULL);
        CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
        if (d) {
            /* M00 = Izz + m l^2 = 1 + 2/4, exact because .5 is read exactly;
             * the com is at (cos q, 0, sin q)/2 after the snapped Rx(pi/2), so
             * G0 = m g l cos q = 981/100 cos q exactly (an unsnapped angle
             * would leave a factor sin(1.57079632679)) */
            sd_expr *want = sd_expr_mul(ctx, sd_expr_rational(ctx, 981, 100),
                                        sd_expr_cos(ctx, sd_model_q(m, 0)));
            CHECK(sd_expr_is_rational(d->M[0], 3, 2));
            CHECK(sd_expr_equal(ctx, d->G[0], want) == 1);
            CHECK(sd_expr_is_zero(d->G[1]));
            CHECK(sd_expr_is_zero(d->M[3])); /* massless l2: nothing on the slider */
        }
        sd_dynamics_free(d);
    }
    sd_model_free(m);
    /* reading from a file that does not exist */
    sd_ctx_clear_error(ctx);
    CHECK(sd_model_read_urdf(ctx, "/nonexistent/x.urdf", NULL, 0) == NULL);
    CHECK(sd_ctx_status(ctx) == SD_EIO);
    sd_ctx_free(ctx);
}

/* Garbage never crashes: every prefix of a real file, and byte flips. */
TEST(test_urdf_prefixes)
{
    FILE *f = fopen("examples/robots/panda.urdf", "rb");
    char *buf;
    long n;
    int fails = 0;
    CHECK(f != NULL);
    if (!f) return;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n);
    CHECK(fread(buf, 1, (size_t)n, f) == (size_t)n);
    fclose(f);
    for (long k = 0; k < n; k += 7) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_read_urdf(ctx, "p.urdf", buf, (size_t)k);
        if (!m) {
            fails++;
            if (strncmp(sd_ctx_errmsg(ctx), "p.urdf:", 7) != 0) {
                CHECK_MSG(0, "prefix %ld: message '%s'", k, sd_ctx_errmsg(ctx));
                k = n;
            }
        }
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
    CHECK(fails > 0);
    {
        uint64_t s = 12345;
        for (int it = 0; it < 300; it++) {
            char *cp = malloc((size_t)n);
            sd_ctx *ctx = sd_ctx_new(NULL, NULL);
            sd_model *m;
            memcpy(cp, buf, (size_t)n);
            for (int j = 0; j < 4; j++) {
                uint64_t at = (test_rng_next(&s) >> 32) % (uint64_t)n;
                cp[at] = (char)(test_rng_next(&s) >> 56);
            }
            m = sd_model_read_urdf(ctx, "p.urdf", cp, (size_t)n);
            CHECK(m != NULL || sd_ctx_errmsg(ctx)[0] != 0);
            sd_model_free(m);
            sd_ctx_free(ctx);
            free(cp);
        }
    }
    free(buf);
}

int main(void)
{
    RUN(test_xml_errors);
    RUN(test_xml_accepts);
    RUN(test_urdf_errors);
    RUN(test_urdf_import);
    RUN(test_urdf_tiny_axis);
    RUN(test_urdf_prefixes);
    return TEST_REPORT();
}
