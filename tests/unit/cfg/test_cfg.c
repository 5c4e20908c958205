/* Unit tests of the INI reader, --set overrides and schema validation (cfg.c).
 * Every expectation is a fact of the documented contract (cfg.h, config.h):
 * what is accepted, what is refused, and what the user is told. */
#include <stdlib.h>
#include <unistd.h>

#include "cfg.h"
#include "check.h"
#include "schema.h"

static char tmpdir[] = "/tmp/mpsfsi_cfg_test_XXXXXX";
static char ini_path[256];

static void write_ini(const char *text)
{
    FILE *f = fopen(ini_path, "w");
    if (!f) {
        perror(ini_path);
        exit(3);
    }
    fputs(text, f);
    fclose(f);
}

static mps_cfg *load(const char *text, const char *const *ov, size_t nov, mps_err *e)
{
    mps_cfg *c = NULL;
    write_ini(text);
    mps_err_clear(e);
    mps_cfg_load(ini_path, ov, nov, &c, e);
    return c;
}

/* Load must fail with MPS_ERR_INPUT; returns the message. */
static const char *load_fails(const char *text, const char *const *ov, size_t nov, mps_err *e)
{
    mps_cfg *c = load(text, ov, nov, e);
    CHECK(c == NULL);
    CHECK(e->status == MPS_ERR_INPUT);
    mps_cfg_destroy(&c);
    return e->msg;
}

#define NOLIM (MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX)
static const mps_param test_schema[] = {
    {"spacing", MPS_PARAM_REAL, NULL, 0, 10, MPS_PARAM_REQUIRED | MPS_PARAM_MIN_OPEN, NULL, 0, "m", "Particle diameter."},
    {"beta", MPS_PARAM_REAL, "0.97", 0, 1, MPS_PARAM_MIN_OPEN | MPS_PARAM_MAX_OPEN, NULL, 0, "", "Free-surface threshold."},
    {"alpha", MPS_PARAM_REAL, "0", 0, 1, 0, NULL, 0, "", "A closed-interval coefficient."},
    {"steps", MPS_PARAM_INT, "10", 1, 100, 0, NULL, 0, "", "A count."},
    {"flag", MPS_PARAM_BOOL, "false", 0, 0, NOLIM, NULL, 0, NULL, "A switch."},
    {"scheme", MPS_PARAM_CHOICE, "mps", 0, 0, 0, "mps|isph|wcsph", 0, NULL, "A choice."},
    {"g", MPS_PARAM_VEC, "0 -9.81", 0, 0, NOLIM, NULL, 2, "m/s^2", "Gravity."},
    {"pts", MPS_PARAM_VEC, "", 0, 100, 0, NULL, 0, "m", "Any number of coordinates."},
    {"label", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL, "Free text."},
    {"speed", MPS_PARAM_REAL, "1", 0, 0, MPS_PARAM_MIN_OPEN | MPS_PARAM_NO_MAX, NULL, 0, "m/s", "A positive speed."},
    {"note", MPS_PARAM_STRING, "", 0, 0, NOLIM, NULL, 0, NULL, "Free text, empty by default."},
    {0}};
static const mps_param *const test_schemas[] = {test_schema};

static mps_section *build(const mps_cfg *c, const char *sec, mps_err *e)
{
    mps_section *s = NULL;
    mps_err_clear(e);
    mps_section_build(c, sec, test_schemas, 1, &s, e);
    return s;
}

/* Build of [t] with one key = value must fail; returns the message. */
static const char *value_fails(const char *key_value, mps_err *e)
{
    char text[512];
    snprintf(text, sizeof text, "[t]\nspacing = 0.01\n%s\n", key_value);
    mps_cfg *c = load(text, NULL, 0, e);
    CHECK(c != NULL);
    mps_section *s = c ? build(c, "t", e) : NULL;
    CHECK(s == NULL);
    CHECK(e->status == MPS_ERR_INPUT);
    mps_section_destroy(&s);
    mps_cfg_destroy(&c);
    return e->msg;
}

static void value_ok(const char *key_value)
{
    char text[512];
    mps_err e = {0};
    snprintf(text, sizeof text, "[t]\nspacing = 0.01\n%s\n", key_value);
    mps_cfg *c = load(text, NULL, 0, &e);
    mps_section *s = c ? build(c, "t", &e) : NULL;
    if (!s)
        fprintf(stderr, "value_ok(%s): %s\n", key_value, e.msg);
    CHECK(s != NULL);
    mps_section_destroy(&s);
    mps_cfg_destroy(&c);
}

static void test_parse(void)
{
    mps_err e = {0};
    mps_cfg *c = load("\xEF\xBB\xBF; comment\n"
                      "# another\n"
                      "\n"
                      "[Simulation]\n"
                      "  End_Time = 0.5   ; trailing comment\n"
                      "spacing=0.01\n"
                      "[body.tank]  # comment after header\n"
                      "file = \"a;b#c.csv\"\n"
                      "empty =\n"
                      "points = 0 0, 1 1\r\n",
                      NULL, 0, &e);
    CHECK(c != NULL);
    if (!c) {
        fprintf(stderr, "%s\n", e.msg);
        return;
    }
    CHECK(mps_cfg_section_count(c) == 2);
    CHECK(strcmp(mps_cfg_section_name(c, 0), "simulation") == 0); /* names are lower-cased */
    CHECK(strcmp(mps_cfg_section_name(c, 1), "body.tank") == 0);
    CHECK(mps_cfg_has_section(c, "body.tank") && !mps_cfg_has_section(c, "fluid"));
    CHECK_HAS(mps_cfg_get(c, "simulation", "end_time"), "0.5");
    CHECK(strcmp(mps_cfg_get(c, "simulation", "end_time"), "0.5") == 0); /* comment and blanks stripped */
    CHECK(strcmp(mps_cfg_get(c, "body.tank", "file"), "a;b#c.csv") == 0); /* quotes protect ; and # */
    CHECK(strcmp(mps_cfg_get(c, "body.tank", "empty"), "") == 0);
    CHECK(strcmp(mps_cfg_get(c, "body.tank", "points"), "0 0, 1 1") == 0); /* CR of CRLF dropped */
    CHECK(mps_cfg_get(c, "simulation", "nokey") == NULL);
    CHECK(mps_cfg_line(c, "simulation", "end_time") == 5);
    CHECK(mps_cfg_line(c, "simulation", "spacing") == 6);
    CHECK(mps_cfg_section_line(c, "body.tank") == 7);
    CHECK(mps_cfg_key_count(c, "body.tank") == 3);
    CHECK(strcmp(mps_cfg_key_name(c, "body.tank", 2), "points") == 0); /* file order */
    CHECK(strcmp(mps_cfg_file(c), ini_path) == 0);
    mps_cfg_destroy(&c);
    CHECK(c == NULL);
}

static void test_syntax_errors(void)
{
    mps_err e = {0};
    char frag[600];
    snprintf(frag, sizeof frag, "%s:3: malformed line 'spacing 0.01'", ini_path);
    CHECK_HAS(load_fails("[simulation]\nend_time = 1\nspacing 0.01\n", NULL, 0, &e), frag);
    snprintf(frag, sizeof frag, "%s:2: malformed line", ini_path);
    CHECK_HAS(load_fails("[simulation\nend_time = 1\n", NULL, 0, &e), "malformed line '[simulation'");
    CHECK_HAS(load_fails("[a]\n[b] x\n", NULL, 0, &e), frag);
    CHECK_HAS(load_fails("[a]\n = 3\n", NULL, 0, &e), "the key before '=' is missing");
    CHECK_HAS(load_fails("[a]\nx = \"open\n", NULL, 0, &e), "unterminated quote");
    CHECK_HAS(load_fails("x = 1\n[a]\n", NULL, 0, &e), ":1: key 'x' comes before any [section]");
    CHECK_HAS(load_fails("[a b]\n", NULL, 0, &e), "bad section name '[a b]'");
    CHECK_HAS(load_fails("[a..b]\n", NULL, 0, &e), "bad section name");
    CHECK_HAS(load_fails("[a]\nmy key = 1\n", NULL, 0, &e), "bad key name 'my key'");
    /* Both lines of a duplicate are named so the user finds the first one. */
    CHECK_HAS(load_fails("[fluid]\ntype = mps\n\n[Fluid]\n", NULL, 0, &e), ":4: duplicate section [fluid] (first at line 1)");
    CHECK_HAS(load_fails("[fluid]\nnu = 1\nNU = 2\n", NULL, 0, &e), ":3: [fluid] duplicate key 'nu' (first at line 2)");
    /* A NUL byte (binary file) must not silently truncate a line. */
    FILE *f = fopen(ini_path, "wb");
    fwrite("[a]\nx = 1\0junk\n", 1, 16, f);
    fclose(f);
    mps_cfg *cn = NULL;
    mps_err_clear(&e);
    CHECK(mps_cfg_load(ini_path, NULL, 0, &cn, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, ":2: malformed line: it contains a NUL byte");
    mps_cfg_destroy(&cn);
    mps_cfg *c = NULL;
    mps_err_clear(&e);
    CHECK(mps_cfg_load("/nonexistent/dir/scene.ini", NULL, 0, &c, &e) == MPS_ERR_INPUT);
    CHECK(c == NULL);
    CHECK_HAS(e.msg, "/nonexistent/dir/scene.ini");
    CHECK_HAS(e.msg, "No such file");
}

static void test_overrides(void)
{
    mps_err e = {0};
    const char *ov[] = {"simulation.spacing=0.02", "solid.integrator.type = newmark", "simulation.threads=2",
                        "output.dir=\"my out\""};
    mps_cfg *c = load("[simulation]\nspacing = 0.01\nend_time = 1\n", ov, 4, &e);
    CHECK(c != NULL);
    if (!c) {
        fprintf(stderr, "%s\n", e.msg);
        return;
    }
    CHECK(strcmp(mps_cfg_get(c, "simulation", "spacing"), "0.02") == 0);
    CHECK(mps_cfg_line(c, "simulation", "spacing") == 0); /* no longer the file's line */
    CHECK(mps_cfg_from_set(c, "simulation", "spacing"));
    CHECK(!mps_cfg_from_set(c, "simulation", "end_time"));
    CHECK(strcmp(mps_cfg_key_name(c, "simulation", 0), "spacing") == 0); /* replaced key keeps its place */
    CHECK(strcmp(mps_cfg_key_name(c, "simulation", 2), "threads") == 0); /* new key goes last */
    /* The section is split at the LAST dot: [solid.integrator] type. */
    CHECK(mps_cfg_has_section(c, "solid.integrator"));
    CHECK(strcmp(mps_cfg_get(c, "solid.integrator", "type"), "newmark") == 0);
    CHECK(strcmp(mps_cfg_get(c, "output", "dir"), "my out") == 0);
    CHECK(mps_cfg_section_count(c) == 3);
    mps_cfg_destroy(&c);

    const char *bad1[] = {"spacing=0.1"}, *bad2[] = {"simulation.spacing"}, *bad3[] = {"simulation.=1"},
               *bad4[] = {".x=1"};
    CHECK_HAS(load_fails("[simulation]\n", bad1, 1, &e), "--set 'spacing=0.1': no '.' between section and key");
    CHECK_HAS(load_fails("[simulation]\n", bad2, 1, &e), "--set 'simulation.spacing': no '='");
    CHECK_HAS(load_fails("[simulation]\n", bad3, 1, &e), "bad key name");
    CHECK_HAS(load_fails("[simulation]\n", bad4, 1, &e), "bad section name");
}

static bool near_is(const char *got, const char *want) { return got && strcmp(got, want) == 0; }

static void test_nearest(void)
{
    const char *keys[] = {"end_time", "spacing", "dt_max", "viscosity"};
    const char *fluids[] = {"mps", "isph"};
    CHECK(near_is(mps_nearest_word("spaceing", keys, 4), "spacing"));  /* one insertion */
    CHECK(near_is(mps_nearest_word("Spacing", keys, 4), "spacing"));   /* case does not count */
    CHECK(near_is(mps_nearest_word("viscocity", keys, 4), "viscosity"));
    CHECK(near_is(mps_nearest_word("visc", keys, 4), "viscosity"));    /* abbreviation */
    CHECK(near_is(mps_nearest_word("mbs", fluids, 2), "mps"));         /* one substitution */
    CHECK(near_is(mps_nearest_word("ipsh", fluids, 2), "isph"));       /* a swap is one typo */
    CHECK(near_is(mps_nearest_word("sapcing", keys, 4), "spacing"));
    CHECK(near_is(mps_nearest_word("dt_mxa", keys, 4), "dt_max"));
    CHECK(mps_nearest_word("beta", keys, 4) == NULL);                      /* nothing close: no guess */
    CHECK(mps_nearest_word("xyz", fluids, 2) == NULL);
    CHECK(mps_nearest_word("mps", fluids, 0) == NULL);
}

static void test_build_values(void)
{
    mps_err e = {0};
    mps_cfg *c = load("[t]\nspacing = 0.01\nsteps = 42\nflag = Yes\nscheme = ISPH\ng = 1.5, -2\npts = 1 2 3\n"
                      "label = hello world\n",
                      NULL, 0, &e);
    mps_section *s = c ? build(c, "t", &e) : NULL;
    CHECK(s != NULL);
    if (!s) {
        fprintf(stderr, "%s\n", e.msg);
        mps_cfg_destroy(&c);
        return;
    }
    CHECK(strcmp(mps_section_name(s), "t") == 0);
    CHECK(strcmp(mps_section_file(s), ini_path) == 0);
    CHECK_REAL(mps_param_real(s, "spacing"), 0.01, 0);
    CHECK(mps_param_int(s, "steps") == 42);
    CHECK_REAL(mps_param_real(s, "steps"), 42, 0); /* an integer may be read as a real */
    CHECK(mps_param_bool(s, "flag"));
    CHECK(mps_param_choice(s, "scheme") == 1);
    mps_real g[3] = {0, 0, 7};
    CHECK(mps_param_vec(s, "g", g, 3) == 2);
    CHECK_REAL(g[0], 1.5, 0);
    CHECK_REAL(g[1], -2, 0);
    CHECK_REAL(g[2], 7, 0); /* untouched beyond the components */
    mps_real p[2];
    CHECK(mps_param_vec(s, "pts", p, 2) == 2); /* truncated to max */
    CHECK(strcmp(mps_param_str(s, "label"), "hello world") == 0);
    /* Defaults fill what is not given, and are reported as not given. */
    CHECK_REAL(mps_param_real(s, "beta"), 0.97, 0);
    CHECK(!mps_param_given(s, "beta") && mps_param_given(s, "spacing"));
    CHECK(strcmp(mps_param_text(s, "beta"), "0.97") == 0);
    CHECK(mps_section_line(s, "steps") == 3 && mps_section_line(s, "beta") == 0);
    /* A wrong getter is a plugin bug: neutral value, no crash. */
    CHECK(mps_param_real(s, "nokey") == 0);
    CHECK(mps_param_bool(s, "spacing") == false);
    mps_err_clear(&e);
    CHECK(mps_section_error(&e, MPS_ERR_INPUT, s, "steps", "too many for %s", "this scene") == MPS_ERR_INPUT);
    char frag[600];
    snprintf(frag, sizeof frag, "%s:3: [t] steps: too many for this scene", ini_path);
    CHECK_HAS(e.msg, frag);
    mps_err_clear(&e);
    mps_section_error(&e, MPS_ERR_INPUT, s, NULL, "whole section");
    snprintf(frag, sizeof frag, "%s:1: [t]: whole section", ini_path);
    CHECK_HAS(e.msg, frag);
    mps_section_destroy(&s);
    CHECK(s == NULL);

    /* A section absent from the file is all defaults (and REQUIRED keys are then missing). */
    s = build(c, "absent", &e);
    CHECK(s == NULL);
    CHECK_HAS(e.msg, "[absent] missing required key 'spacing' (a real number in (0, 10] m)");
    mps_cfg_destroy(&c);
}

static void test_value_errors(void)
{
    mps_err e = {0};
    /* Open bounds are excluded and said with round brackets, closed ones with square. */
    CHECK_HAS(value_fails("beta = 1", &e), "[t] beta = 1: 1 is outside the allowed range (0, 1)");
    CHECK_HAS(value_fails("beta = 0", &e), "(0, 1)");
    value_ok("beta = 0.999");
    CHECK_HAS(value_fails("alpha = 1.0001", &e), "outside the allowed range [0, 1]");
    value_ok("alpha = 1");
    value_ok("alpha = 0");
    CHECK_HAS(value_fails("speed = -3", &e), "outside the allowed range (0, +inf) m/s");
    CHECK_HAS(value_fails("spacing2 = 1", &e), "unknown key 'spacing2'");
    CHECK_HAS(value_fails("steps = 0", &e), "[1, 100]");
    CHECK_HAS(value_fails("steps = 2.5", &e), "'2.5' is not an integer; expected an integer in [1, 100]");
    CHECK_HAS(value_fails("alpha = abc", &e), "'abc' is not a real number");
    CHECK_HAS(value_fails("alpha = nan", &e), "not a real number");
    CHECK_HAS(value_fails("alpha = 1e999", &e), "not a real number");
    CHECK_HAS(value_fails("alpha = 0.5x", &e), "not a real number");
    CHECK_HAS(value_fails("alpha =", &e), "empty value");
    CHECK_HAS(value_fails("flag = maybe", &e), "'maybe' is not a boolean; expected true/false, yes/no, on/off or 1/0");
    const char *bools[] = {"flag = true", "flag = FALSE", "flag = on", "flag = off", "flag = 1", "flag = 0", "flag = no"};
    for (size_t i = 0; i < sizeof bools / sizeof bools[0]; i++)
        value_ok(bools[i]);
    CHECK_HAS(value_fails("scheme = mbs", &e), "'mbs' is not a valid choice (did you mean 'mps'?); expected one of: mps, isph, wcsph");
    CHECK_HAS(value_fails("g = 1", &e), "got 1 number; expected 2 real numbers separated by spaces or commas");
    CHECK_HAS(value_fails("g = 1 2 3", &e), "got 3 numbers");
    CHECK_HAS(value_fails("g = 1 x", &e), "component 2 'x' is not a real number");
    CHECK_HAS(value_fails("pts = 1 200", &e), "component 2 (200) is outside the allowed range [0, 100] m");
    CHECK_HAS(value_fails("pts = ,", &e), "got 0 numbers");
    value_ok("pts = 1,2,,3");
    value_ok("g = -1e3\t2");
}

static void test_unknown_key(void)
{
    mps_err e = {0};
    const char *m = value_fails("spaceing = 1", &e);
    char frag[600];
    /* The brief's example, word for word: line, section, key, suggestion, valid keys. */
    snprintf(frag, sizeof frag, "%s:3: [t] unknown key 'spaceing' — did you mean 'spacing'? Valid keys: spacing, beta,", ini_path);
    CHECK_HAS(m, frag);
    m = value_fails("zzz = 1", &e);
    CHECK_HAS(m, "unknown key 'zzz'. Valid keys: spacing, beta");
    CHECK_LACKS(m, "did you mean");
    /* Several problems at once are all reported, one per line. */
    mps_cfg *c = load("[t]\nspaceing = 1\nbeta = 2\n", NULL, 0, &e);
    mps_section *s = c ? build(c, "t", &e) : NULL;
    CHECK(s == NULL);
    CHECK_HAS(e.msg, "unknown key 'spaceing'");
    CHECK_HAS(e.msg, "\n");
    CHECK_HAS(e.msg, ":3: [t] beta = 2: 2 is outside the allowed range (0, 1)");
    CHECK_HAS(e.msg, "missing required key 'spacing'");
    mps_cfg_destroy(&c);
    /* A bad value given by --set is said to come from --set. */
    const char *ov[] = {"t.beta=5"};
    c = load("[t]\nspacing = 1\n", ov, 1, &e);
    s = c ? build(c, "t", &e) : NULL;
    CHECK(s == NULL);
    snprintf(frag, sizeof frag, "%s: [t] beta (--set) = 5: 5 is outside", ini_path);
    CHECK_HAS(e.msg, frag);
    mps_cfg_destroy(&c);
}

static void test_schema_union(void)
{
    static const mps_param extra[] = {{"e", MPS_PARAM_REAL, "1", 0, 0, MPS_PARAM_MIN_OPEN | MPS_PARAM_NO_MAX, NULL, 0, "Pa", "Young's modulus."},
                                      {0}};
    static const mps_param clash[] = {{"beta", MPS_PARAM_REAL, "0.5", 0, 1, 0, NULL, 0, "", "Clash."}, {0}};
    const mps_param *const two[] = {test_schema, extra}, *const bad[] = {test_schema, clash};
    mps_err e = {0};
    mps_cfg *c = load("[t]\nspacing = 1\ne = 0\n", NULL, 0, &e);
    mps_section *s = NULL;
    CHECK(mps_section_build(c, "t", two, 2, &s, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, "[t] e = 0: 0 is outside the allowed range (0, +inf) Pa");
    mps_err_clear(&e);
    CHECK(mps_section_build(c, "t", bad, 2, &s, &e) == MPS_ERR_INTERNAL);
    CHECK_HAS(e.msg, "'beta' twice");
    mps_cfg_destroy(&c);
}

static void test_schema_check(void)
{
    mps_err e = {0};
    /* The core's own schemas are sound (defaults parse and lie in range). */
    const mps_param *core[] = {mps_schema_simulation, mps_schema_plugins, mps_schema_output, mps_schema_body,
                               mps_schema_group, mps_schema_probe, mps_schema_role_type};
    for (size_t i = 0; i < sizeof core / sizeof core[0]; i++) {
        mps_err_clear(&e);
        CHECK(mps_schema_check(core[i], "core", &e) == MPS_OK);
        if (e.status)
            fprintf(stderr, "%s\n", e.msg);
    }
    CHECK(mps_schema_check(test_schema, "test", &e) == MPS_OK);
    static const mps_param bad_default[] = {{"beta", MPS_PARAM_REAL, "1", 0, 1, MPS_PARAM_MAX_OPEN, NULL, 0, "", "x"}, {0}};
    static const mps_param no_choices[] = {{"kind", MPS_PARAM_CHOICE, "a", 0, 0, 0, "", 0, NULL, "x"}, {0}};
    static const mps_param dup[] = {{"a", MPS_PARAM_INT, "1", 0, 9, 0, NULL, 0, "", "x"},
                                    {"a", MPS_PARAM_INT, "1", 0, 9, 0, NULL, 0, "", "x"}, {0}};
    static const mps_param no_help[] = {{"a", MPS_PARAM_INT, "1", 0, 9, 0, NULL, 0, "", NULL}, {0}};
    static const mps_param upper[] = {{"Beta", MPS_PARAM_INT, "1", 0, 9, 0, NULL, 0, "", "x"}, {0}};
    static const mps_param req_def[] = {{"a", MPS_PARAM_INT, "1", 0, 9, MPS_PARAM_REQUIRED, NULL, 0, "", "x"}, {0}};
    mps_err_clear(&e);
    CHECK(mps_schema_check(bad_default, "plugin x.y", &e) == MPS_ERR_INTERNAL);
    CHECK_HAS(e.msg, "schema of plugin x.y: key 'beta': default '1' is invalid: 1 is outside the allowed range [0, 1)");
    mps_err_clear(&e);
    CHECK(mps_schema_check(no_choices, "p", &e) == MPS_ERR_INTERNAL);
    CHECK_HAS(e.msg, "'kind'");
    mps_err_clear(&e);
    CHECK(mps_schema_check(dup, "p", &e) == MPS_ERR_INTERNAL);
    CHECK_HAS(e.msg, "declared twice");
    mps_err_clear(&e);
    CHECK(mps_schema_check(no_help, "p", &e) == MPS_ERR_INTERNAL);
    mps_err_clear(&e);
    CHECK(mps_schema_check(upper, "p", &e) == MPS_ERR_INTERNAL);
    mps_err_clear(&e);
    CHECK(mps_schema_check(req_def, "p", &e) == MPS_ERR_INTERNAL);
    char why[256];
    CHECK(mps_param_parse_check(&test_schema[1], "0.5", why, sizeof why) == MPS_OK);
    CHECK(mps_param_parse_check(&test_schema[1], "1.5", why, sizeof why) == MPS_ERR_INPUT);
    CHECK_HAS(why, "(0, 1)");
}

/* What mps_section_print writes reads back to the same values. */
static void test_print_roundtrip(void)
{
    mps_err e = {0};
    mps_cfg *c = load("[t]\nspacing = 0.25\nlabel = \"semi;colon\"\nsteps = 7\n", NULL, 0, &e);
    mps_section *s = c ? build(c, "t", &e) : NULL;
    CHECK(s != NULL);
    if (!s) {
        mps_cfg_destroy(&c);
        return;
    }
    char printed[4096];
    FILE *f = fmemopen(printed, sizeof printed, "w");
    mps_section_print(s, f);
    fclose(f);
    CHECK_HAS(printed, "[t]\n");
    CHECK_HAS(printed, "beta = 0.97  ; default\n");
    CHECK_HAS(printed, "steps = 7\n");
    CHECK_HAS(printed, "; pts = (not set)\n");
    CHECK_HAS(printed, "; note = (empty)  ; default\n"); /* not "note =", which would read back as given */
    mps_section *s2 = NULL;
    mps_cfg *c2 = load(printed, NULL, 0, &e);
    if (c2)
        mps_section_build(c2, "t", test_schemas, 1, &s2, &e);
    CHECK(s2 != NULL);
    if (s2) {
        CHECK(strcmp(mps_param_str(s2, "label"), "semi;colon") == 0);
        CHECK_REAL(mps_param_real(s2, "spacing"), 0.25, 0);
        CHECK(mps_param_int(s2, "steps") == 7);
        CHECK_REAL(mps_param_real(s2, "beta"), 0.97, 0);
        CHECK(!mps_param_given(s2, "note")); /* the empty default stays a default */
    }
    mps_section_destroy(&s2);
    mps_cfg_destroy(&c2);
    mps_section_destroy(&s);
    mps_cfg_destroy(&c);
}

static void test_markdown(void)
{
    char md[8192];
    FILE *f = fmemopen(md, sizeof md, "w");
    mps_schema_markdown("[t]", test_schema, f);
    fclose(f);
    CHECK_HAS(md, "### [t]\n");
    CHECK_HAS(md, "| key | type | default | range / choices | unit | description |\n");
    CHECK_HAS(md, "| `spacing` | real | **required** | (0, 10] | m | Particle diameter. |\n");
    CHECK_HAS(md, "| `scheme` | choice | `mps` | mps, isph, wcsph |");
    CHECK_HAS(md, "| `g` | vector(2) | `0 -9.81` |  | m/s^2 |");
    CHECK_LACKS(md, "mps|isph"); /* a raw '|' would break the table */
    /* Integer bounds in full, as a user would type them. */
    static const mps_param big[] = {{"n", MPS_PARAM_INT, "0", 0, 2000000000, 0, NULL, 0, "", "Count."}, {0}};
    f = fmemopen(md, sizeof md, "w");
    mps_schema_markdown(NULL, big, f);
    fclose(f);
    CHECK_HAS(md, "| `n` | integer | `0` | [0, 2000000000] |");
    char rng[64];
    mps_param_range_text(&test_schema[9], rng, sizeof rng);
    CHECK(strcmp(rng, "(0, +inf)") == 0);
    mps_param_range_text(&test_schema[4], rng, sizeof rng); /* a bool has no range */
    CHECK(strcmp(rng, "") == 0);
}

static void test_check_sections(void)
{
    mps_err e = {0};
    const char *known[] = {"simulation", "fluid", "body.*", "probe.*"};
    mps_cfg *c = load("[simulation]\n[body.tank]\n[fluidd]\n[bodi.plate]\n[body]\n", NULL, 0, &e);
    CHECK(mps_cfg_check_sections(c, known, 4, &e) == MPS_ERR_INPUT);
    CHECK_HAS(e.msg, ":3: unknown section [fluidd] — did you mean [fluid]? Known sections: [simulation], [fluid], [body.NAME], [probe.NAME]");
    CHECK_HAS(e.msg, ":4: unknown section [bodi.plate] — did you mean [body.plate]?");
    CHECK_HAS(e.msg, ":5: unknown section [body]"); /* a family needs a NAME */
    CHECK_LACKS(e.msg, "[body.tank] —");
    mps_cfg_destroy(&c);
    c = load("[simulation]\n[body.tank]\n", NULL, 0, &e);
    CHECK(mps_cfg_check_sections(c, known, 4, &e) == MPS_OK);
    mps_cfg_destroy(&c);
}

/* Garbage in: the reader either accepts the file or refuses it with MPS_ERR_INPUT
 * and a message that starts with the file name (never crashes, never another
 * status). Deterministic pseudo-random files from INI-like fragments; run under
 * the sanitizers this also checks memory safety. */
static void test_garbage(void)
{
    static const char *const bits[] = {"[", "]", "=", "a", "B", ".", ";", "#", "\"", " ", "\t", "\n", "\r\n",
                                       "body.x", "key", "1e3", "\xEF\xBB\xBF", "[s]\n", "k = v\n", "é"};
    const size_t nbits = sizeof bits / sizeof bits[0];
    unsigned long long x = 88172645463325252ull; /* xorshift64 seed: the same files every run */
    int refused = 0, accepted = 0;
    for (int file = 0; file < 400; file++) {
        char text[2048] = "";
        size_t len = 0;
        int nfrag = 1 + file % 12; /* short files are often valid, long ones rarely */
        for (int k = 0; k < nfrag; k++) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            const char *b = bits[x % nbits];
            size_t bl = strlen(b);
            if (len + bl + 1 < sizeof text) {
                memcpy(text + len, b, bl + 1);
                len += bl;
            }
        }
        mps_err e = {0};
        mps_cfg *c = load(text, NULL, 0, &e);
        if (c) {
            accepted++;
            CHECK(e.status == MPS_OK);
        } else {
            refused++;
            CHECK(e.status == MPS_ERR_INPUT);
            CHECK(strncmp(e.msg, ini_path, strlen(ini_path)) == 0);
        }
        mps_cfg_destroy(&c);
    }
    if (!(refused > 0 && accepted > 0))
        fprintf(stderr, "garbage: %d refused, %d accepted\n", refused, accepted);
    CHECK(refused > 0 && accepted > 0); /* the corpus exercises both outcomes */
}

int main(void)
{
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 3;
    }
    snprintf(ini_path, sizeof ini_path, "%s/scene.ini", tmpdir);
    test_parse();
    test_syntax_errors();
    test_overrides();
    test_nearest();
    test_build_values();
    test_value_errors();
    test_unknown_key();
    test_schema_union();
    test_schema_check();
    test_print_roundtrip();
    test_markdown();
    test_check_sections();
    test_garbage();
    unlink(ini_path);
    rmdir(tmpdir);
    return CHECK_DONE();
}
