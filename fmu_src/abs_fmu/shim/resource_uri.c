/*
 * resource_uri.c - fmi2Instantiate's fmuResourceLocation, read as RFC 8089 says.
 *
 * pythonfmu 0.7.0 decodes only "%20" and deletes the first "file://" (fmi2.cpp:85-95): FMPy's own
 * URI for a folder with '+', '(' or 'é' (pathlib's as_uri) and "file:/p" became a path that does
 * not exist, and pythonfmu then called a NULL class (SIGSEGV). The shim decodes the URI itself and
 * checks the folder before pythonfmu runs.
 */
#include "shim.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

static int hex_digit(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The path part of a file URI (after "file:"), percent-decoded into out; 0 with why on failure. */
static int decode_path(const char *uri, const char *rest, char *out, size_t out_size, char *why, size_t why_size)
{
    size_t n = 0;

    if (rest[0] == '/' && rest[1] == '/') { /* an authority: empty or localhost, this machine */
        const char *host = rest + 2, *end = strchr(host, '/');
        size_t host_len = end ? (size_t)(end - host) : strlen(host);
        if (end == NULL || !(host_len == 0 || (host_len == 9 && strncasecmp(host, "localhost", 9) == 0))) {
            snprintf(why, why_size, "fmuResourceLocation \"%.1000s\" names host \"%.*s\": only a folder of "
                     "this machine (file:///path, file://localhost/path) can be used", uri,
                     (int)(host_len > 200 ? 200 : host_len), host);
            return 0;
        }
        rest = end;
    }
    if (rest[0] != '/') {
        snprintf(why, why_size, "fmuResourceLocation \"%.1000s\" is not an absolute file URI "
                 "(file:///path)", uri);
        return 0;
    }
    for (; *rest; rest++) {
        char c = *rest;
        if (c == '%') {
            int hi = hex_digit(rest[1]), lo = hi < 0 ? -1 : hex_digit(rest[2]);
            if (hi < 0 || lo < 0 || (hi == 0 && lo == 0)) {
                snprintf(why, why_size, "fmuResourceLocation \"%.1000s\" has a malformed percent-escape "
                         "\"%.3s\" at offset %zu (RFC 3986: %% and two hexadecimal digits, not %%00)",
                         uri, rest, (size_t)(rest - uri));
                return 0;
            }
            c = (char)(hi * 16 + lo);
            rest += 2;
        }
        if (n + 1 >= out_size) {
            snprintf(why, why_size, "fmuResourceLocation \"%.200s...\" is too long", uri);
            return 0;
        }
        out[n++] = c;
    }
    out[n] = '\0';
    return 1;
}

/* slavemodule.txt names the model's .py file (its first line, without ".py"), as pythonfmu reads it. */
static int check_folder(const char *uri, const char *path, char *why, size_t why_size)
{
    char file[4200], module[512];
    FILE *f;

    snprintf(file, sizeof(file), "%s/slavemodule.txt", path);
    if ((f = fopen(file, "r")) == NULL) {
        snprintf(why, why_size, "fmuResourceLocation \"%.1000s\" is the folder \"%.1000s\", which has no "
                 "readable slavemodule.txt: not this FMU's unpacked resources folder", uri, path);
        return 0;
    }
    if (fgets(module, sizeof(module), f) == NULL)
        module[0] = '\0';
    fclose(f);
    module[strcspn(module, "\r\n")] = '\0';
    snprintf(file, sizeof(file), "%s/%s.py", path, module);
    if (module[0] == '\0' || access(file, R_OK) != 0) {
        snprintf(why, why_size, "fmuResourceLocation \"%.1000s\" is the folder \"%.1000s\", whose "
                 "slavemodule.txt names \"%.200s\", but %.200s.py is not readable there", uri, path,
                 module, module);
        return 0;
    }
    return 1;
}

int resource_folder(const char *uri, char *path, size_t path_size, char *why, size_t why_size)
{
    size_t n;

    if (strncasecmp(uri, "file:", 5) == 0) {
        if (!decode_path(uri, uri + 5, path, path_size, why, why_size))
            return 0;
    } else if (uri[0] == '/') { /* a plain path, as some importers pass: taken as it is */
        if (strlen(uri) >= path_size) {
            snprintf(why, why_size, "fmuResourceLocation \"%.200s...\" is too long", uri);
            return 0;
        }
        strcpy(path, uri);
    } else {
        snprintf(why, why_size, "fmuResourceLocation \"%.1000s\" is neither a file URI (file:///path) nor "
                 "an absolute path", uri);
        return 0;
    }
    for (n = strlen(path); n > 1 && path[n - 1] == '/'; n--)
        path[n - 1] = '\0';
    return check_folder(uri, path, why, why_size);
}

int misread_by_pythonfmu(const char *path)
{
    size_t bad_at;
    return strstr(path, "%20") != NULL || strstr(path, "file://") != NULL || utf8_invalid(path, &bad_at);
}

int is_a_copy_with_guid(const char *folder, const char *guid)
{
    char file[4200], copy[256] = "", model[256] = "";
    FILE *f;

    snprintf(file, sizeof(file), "%s/%s", folder, COPY_GUID_FILE);
    if ((f = fopen(file, "r")) == NULL)
        return 0;
    if (fgets(copy, sizeof(copy), f) == NULL || fgets(model, sizeof(model), f) == NULL)
        copy[0] = '\0';
    fclose(f);
    copy[strcspn(copy, "\r\n")] = '\0';
    model[strcspn(model, "\r\n")] = '\0';
    return copy[0] != '\0' && strcmp(copy, guid) == 0 && strcmp(model, MODEL_GUID) == 0;
}
