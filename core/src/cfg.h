/* Internal: INI loading (iniparser), command-line overrides and schema validation. */
#ifndef MPS_CFG_H
#define MPS_CFG_H

#include <stdio.h>

#include "mpsfsi/config.h"

typedef struct mps_cfg mps_cfg; /* a parsed INI file plus --set overrides */

/* Load path. overrides are "section.key=value" strings (section may itself
 * contain dots: the key is the text after the LAST dot before '='). A missing
 * or unreadable file, a syntax error (with its line), a duplicate section or
 * key, a malformed override: MPS_ERR_INPUT with "FILE:LINE: ..." messages. */
mps_status mps_cfg_load(const char *path, const char *const *overrides, size_t n_overrides,
                        mps_cfg **out, mps_err *e);
void mps_cfg_destroy(mps_cfg **c);

const char *mps_cfg_file(const mps_cfg *c);
size_t mps_cfg_section_count(const mps_cfg *c);
const char *mps_cfg_section_name(const mps_cfg *c, size_t i); /* file order, lower case */
bool mps_cfg_has_section(const mps_cfg *c, const char *section);
/* Raw text of section.key (after overrides), or NULL. */
const char *mps_cfg_get(const mps_cfg *c, const char *section, const char *key);
int mps_cfg_line(const mps_cfg *c, const char *section, const char *key); /* 0 if unknown */
/* Keys of a section in file order (overrides that add keys come last). */
size_t mps_cfg_key_count(const mps_cfg *c, const char *section);
const char *mps_cfg_key_name(const mps_cfg *c, const char *section, size_t i);

/* Validate one section against the union of schemas[0..nschemas) and build the
 * typed section. Checks: every key present in the INI is declared (else
 * "unknown key 'X' — did you mean 'Y'?" plus the valid keys), types parse, values in
 * range (message gives the allowed range/choices and unit), REQUIRED keys
 * present. Missing optional keys take the schema default. section_name need not
 * exist in the file (then all defaults). */
mps_status mps_section_build(const mps_cfg *c, const char *section_name,
                             const mps_param *const *schemas, size_t nschemas, mps_section **out,
                             mps_err *e);
void mps_section_destroy(mps_section **s);
/* The file's keys that mps_section_build set aside because `type` was replaced by --set and the
 * new type does not declare them ("key (line N), ..."), or NULL. */
const char *mps_section_set_aside(const mps_section *s);
/* Print "[name]" then "key = value" lines, marking defaults with "; default". */
void mps_section_print(const mps_section *s, FILE *f);

/* Helpers shared with the loader/CLI: Levenshtein-nearest of word among
 * candidates (NULL if none is close), and schema self-check (defaults parse
 * and lie in range; choices non-empty): MPS_ERR_INTERNAL naming the key. */
const char *mps_nearest_word(const char *word, const char *const *candidates, size_t n);
mps_status mps_schema_check(const mps_param *schema, const char *owner, mps_err *e);
/* Parse one value as the schema says (used for defaults too). */
mps_status mps_param_parse_check(const mps_param *p, const char *text, char *why, size_t why_len);

/* --- additions (cfg owner) ------------------------------------------------ */
/* Line of a section's [header] (0 if absent or created by --set). */
int mps_cfg_section_line(const mps_cfg *c, const char *section);
/* Was section.key given (or replaced) by a --set override? */
bool mps_cfg_from_set(const mps_cfg *c, const char *section, const char *key);
/* Every section of the file must match one of known[]: a name ("simulation")
 * or a family pattern ending in ".*" ("body.*" matches [body.tank], not [body]).
 * Else MPS_ERR_INPUT listing each unknown section with its line, the nearest
 * known name and the known list. */
mps_status mps_cfg_check_sections(const mps_cfg *c, const char *const *known, size_t nknown, mps_err *e);
/* The allowed interval of a REAL/INT/VEC key as users see it in messages:
 * "(0, 1)", "[0, 10]", "(0, +inf)"; "" when the key has no bounds. */
void mps_param_range_text(const mps_param *p, char *buf, size_t n);
/* Print several built sections (the resolved configuration), blank-line separated. */
void mps_sections_print(const mps_section *const *secs, size_t n, FILE *f);
/* A markdown table of a schema (key, type, default, range/choices, unit, help),
 * preceded by "### title" when title is not NULL: docs/config.md is generated from it. */
void mps_schema_markdown(const char *title, const mps_param *schema, FILE *f);

#endif
