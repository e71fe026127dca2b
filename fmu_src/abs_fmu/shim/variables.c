/*
 * variables.c - the FMU's variables, as its modelDescription.xml declares them.
 *
 * The builder generates model_table.h from the completed modelDescription.xml (harness/build/
 * model_table.py) and compiles the shim with -include it: the table is an importer's reading of
 * that file by construction, so the shim can refuse an unknown value reference or a getter of the
 * wrong type before pythonfmu sees it (pythonfmu turns the Python exception it would raise into a
 * destroyed instance: docs/dev/issue-11-findings.md section 2.1).
 */
#include "shim.h"

#include <stdint.h>

#ifndef MODEL_VARIABLES
#error "compile with -include model_table.h (abs_cosim.build generates it)"
#endif

#define ROW(vr, type, causality, variability, name) \
    {vr, TYPE_##type, CAUSALITY_##causality, VARIABILITY_##variability, name},
static const ModelVariable TABLE[] = {MODEL_VARIABLES(ROW){0, TYPE_Real, CAUSALITY_local, VARIABILITY_constant, NULL}};
#undef ROW

const size_t model_variable_count = sizeof(TABLE) / sizeof(TABLE[0]) - 1; /* less the end marker */

const ModelVariable *model_variable(fmi2ValueReference vr)
{
    size_t i;

    /* pythonfmu numbers the variables 0..n-1 in order: the direct hit is the rule */
    if (vr < model_variable_count && TABLE[vr].vr == vr)
        return &TABLE[vr];
    for (i = 0; i < model_variable_count; i++)
        if (TABLE[i].vr == vr)
            return &TABLE[i];
    return NULL;
}

const char *type_name(VariableType type)
{
    static const char *const names[] = {"Real", "Integer", "Boolean", "String", "Enumeration"};
    return (unsigned)type < sizeof(names) / sizeof(names[0]) ? names[type] : "?";
}

const char *causality_name(Causality causality)
{
    static const char *const names[] = {"a parameter", "a calculated parameter", "an input",
                                        "an output", "a local variable", "the independent variable"};
    return (unsigned)causality < sizeof(names) / sizeof(names[0]) ? names[causality] : "?";
}

int utf8_invalid(const char *text, size_t *bad_at)
{
    const unsigned char *p = (const unsigned char *)text, *start = p;

    while (*p) {
        uint32_t code;
        int more, k;

        if (*p < 0x80) {
            p++;
            continue;
        }
        if (*p >= 0xc2 && *p <= 0xdf) {
            code = *p & 0x1f; more = 1;
        } else if (*p >= 0xe0 && *p <= 0xef) {
            code = *p & 0x0f; more = 2;
        } else if (*p >= 0xf0 && *p <= 0xf4) {
            code = *p & 0x07; more = 3;
        } else { /* a continuation byte first, 0xc0/0xc1 (overlong), > 0xf4 (> U+10FFFF) */
            goto bad;
        }
        for (k = 1; k <= more; k++) {
            if ((p[k] & 0xc0) != 0x80)
                goto bad;
            code = (code << 6) | (p[k] & 0x3f);
        }
        if ((more == 2 && code < 0x800) || (more == 3 && code < 0x10000) || /* overlong */
            (code >= 0xd800 && code <= 0xdfff) || code > 0x10ffff)           /* surrogate, too big */
            goto bad;
        p += more + 1;
    }
    return 0;
bad:
    *bad_at = (size_t)(p - start);
    return 1;
}
