/* The JSON writer. Facts checked: RFC 8259 escapes for quote, backslash and
 * control characters; UTF-8 passes through; non-finite numbers become null;
 * every number reads back as exactly the double written; nesting and commas
 * give a document a strict JSON parser accepts with the same values
 * (python3's json module, when installed); an unbalanced end is refused. */
#include <math.h>

#include "io_test.h"

static mps_json *build(void)
{
    mps_json *j = mps_json_new();
    mps_json_obj_begin(j, NULL);
    mps_json_str(j, "s", "a\"b\\c\nd\te\x01" "f\x1f" "/\xc3\xa9"); /* split: \x takes all hex digits */
    mps_json_str(j, "key \"q\"", "v");
    mps_json_str(j, "none", NULL);
    mps_json_num(j, "tenth", 0.1);
    mps_json_num(j, "third", 1.0 / 3.0);
    mps_json_num(j, "tiny", 4.9e-324);
    mps_json_num(j, "nan", NAN);
    mps_json_num(j, "inf", -INFINITY);
    mps_json_int(j, "big", -9007199254740993LL);
    mps_json_bool(j, "yes", true);
    mps_json_arr_begin(j, "list");
    mps_json_int(j, NULL, 1);
    mps_json_obj_begin(j, NULL);
    mps_json_bool(j, "no", false);
    mps_json_obj_end(j);
    mps_json_arr_begin(j, NULL);
    mps_json_arr_end(j);
    mps_json_arr_end(j);
    mps_json_obj_begin(j, "empty");
    mps_json_obj_end(j);
    mps_json_obj_end(j);
    return j;
}

/* The number after "key": in text, parsed back. */
static double number_of(const char *text, const char *key)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    const char *s = strstr(text, pat);
    return s ? strtod(s + strlen(pat), NULL) : -12345.0;
}

static void test_text(void)
{
    mps_json *j = build();
    const char *t = mps_json_text(j);
    CHECK(t != NULL);
    if (!t)
        return;
    CHECK(strstr(t, "\"s\": \"a\\\"b\\\\c\\nd\\te\\u0001f\\u001f/\xc3\xa9\""));
    CHECK(strstr(t, "\"key \\\"q\\\"\": \"v\""));
    CHECK(strstr(t, "\"none\": null"));
    CHECK(strstr(t, "\"tenth\": 0.1,")); /* shortest exact form */
    CHECK(number_of(t, "third") == 1.0 / 3.0);
    CHECK(number_of(t, "tiny") == 4.9e-324);
    CHECK(strstr(t, "\"nan\": null") && strstr(t, "\"inf\": null"));
    CHECK(strstr(t, "\"big\": -9007199254740993"));
    CHECK(strstr(t, "\"empty\": {}"));
    /* No raw control character other than the newlines of the layout. */
    int raw = 0;
    for (const char *c = t; *c; c++)
        raw += (unsigned char)*c < 0x20 && *c != '\n';
    CHECK(raw == 0);
    mps_json_free(&j);
    CHECK(j == NULL);
}

static void test_python_parses(const char *dir)
{
    if (system("command -v python3 >/dev/null 2>&1") != 0) {
        printf("SKIP strict parse: python3 not installed\n");
        return;
    }
    mps_json *j = build();
    char path[4200], cmd[8800];
    snprintf(path, sizeof path, "%s/doc.json", dir);
    mps_err e = {0};
    CHECK_ST(mps_json_write_file(j, path, &e), MPS_OK, &e);
    mps_json_free(&j);
    /* Values as a strict parser sees them (json.loads rejects NaN only with
     * parse_constant; we make it reject it). */
    snprintf(cmd, sizeof cmd,
             "python3 -c 'import json,sys\n"
             "def bad(x): raise ValueError(x)\n"
             "d = json.load(open(sys.argv[1], encoding=\"utf-8\"), parse_constant=bad)\n"
             "assert d[\"s\"] == \"a\\\"b\\\\c\\nd\\te\\x01f\\x1f/\\u00e9\", repr(d[\"s\"])\n"
             "assert d[\"key \\\"q\\\"\"] == \"v\" and d[\"none\"] is None\n"
             "assert d[\"tenth\"] == 0.1 and d[\"third\"] == 1/3 and d[\"tiny\"] == 5e-324\n"
             "assert d[\"nan\"] is None and d[\"inf\"] is None and d[\"big\"] == -9007199254740993\n"
             "assert d[\"list\"] == [1, {\"no\": False}, []] and d[\"empty\"] == {} and d[\"yes\"] is True\n"
             "' '%s'",
             path);
    CHECK(system(cmd) == 0);
}

static void test_unbalanced(const char *dir)
{
    mps_json *j = mps_json_new();
    mps_json_obj_begin(j, NULL);
    mps_json_obj_end(j);
    mps_json_obj_end(j); /* one end too many */
    CHECK(mps_json_text(j) == NULL);
    char path[4200];
    snprintf(path, sizeof path, "%s/bad.json", dir);
    mps_err e = {0};
    CHECK_ST(mps_json_write_file(j, path, &e), MPS_ERR_INTERNAL, &e);
    CHECK(io_count_entries(dir, "bad.json") == 0);
    mps_json_free(&j);
}

int main(void)
{
    char *dir = io_tmpdir("io_json");
    test_text();
    test_python_parses(dir);
    test_unbalanced(dir);
    return io_finish("test_io_json", dir);
}
