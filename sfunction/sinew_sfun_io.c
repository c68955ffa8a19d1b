/* Readers for ControlSet XML and storage tables; see sinew_sfun_io.h. */
#include "sinew_sfun_io.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void set_err(char *err, size_t n, const char *fmt, ...) {
    va_list args;
    if (err == NULL || n == 0) return;
    va_start(args, fmt);
    vsnprintf(err, n, fmt, args);
    va_end(args);
}

static char *dup_range(const char *begin, const char *end) {
    size_t len = (size_t)(end - begin);
    char *s = (char *)malloc(len + 1);
    if (s == NULL) return NULL;
    memcpy(s, begin, len);
    s[len] = '\0';
    return s;
}

/* Reads a whole file into a terminated buffer; null on failure. */
static char *slurp(const char *path, char *err, size_t n) {
    FILE *f = fopen(path, "rb");
    long size;
    char *text;
    if (f == NULL) {
        set_err(err, n, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        set_err(err, n, "%s: cannot read", path);
        return NULL;
    }
    text = (char *)malloc((size_t)size + 1);
    if (text == NULL) {
        fclose(f);
        set_err(err, n, "%s: out of memory", path);
        return NULL;
    }
    if (size > 0 && fread(text, 1, (size_t)size, f) != (size_t)size) {
        free(text);
        fclose(f);
        set_err(err, n, "%s: cannot read", path);
        return NULL;
    }
    text[size] = '\0';
    fclose(f);
    return text;
}

void sinew_curve_set_free(sinew_curve_set *set) {
    int i;
    if (set == NULL) return;
    for (i = 0; i < set->n; ++i) {
        free(set->curves[i].name);
        free(set->curves[i].t);
        free(set->curves[i].v);
    }
    free(set->curves);
    set->curves = NULL;
    set->n = 0;
    set->in_degrees = 0;
}

static int add_curve(sinew_curve_set *set, char *name, int n, double *t, double *v, int steps,
                     int extrapolate) {
    sinew_curve *grown =
        (sinew_curve *)realloc(set->curves, (size_t)(set->n + 1) * sizeof(sinew_curve));
    if (grown == NULL) return -1;
    set->curves = grown;
    grown[set->n].name = name;
    grown[set->n].n = n;
    grown[set->n].t = t;
    grown[set->n].v = v;
    grown[set->n].use_steps = steps;
    grown[set->n].extrapolate = extrapolate;
    set->n++;
    return 0;
}

double sinew_curve_value(const sinew_curve *c, double t) {
    int segment = 0;
    return sinew_curve_value_near(c, t, &segment);
}

double sinew_curve_value_near(const sinew_curve *c, double t, int *segment) {
    int lo, hi;
    if (c->n == 1) return c->v[0];
    if (t <= c->t[0]) {
        if (c->extrapolate && !c->use_steps && t < c->t[0])
            return c->v[0] + (c->v[1] - c->v[0]) * (t - c->t[0]) / (c->t[1] - c->t[0]);
        return c->v[0];
    }
    if (t >= c->t[c->n - 1]) {
        int k = c->n - 1;
        if (c->extrapolate && !c->use_steps && t > c->t[k])
            return c->v[k] + (c->v[k] - c->v[k - 1]) * (t - c->t[k]) / (c->t[k] - c->t[k - 1]);
        return c->v[k];
    }
    /* The node interval with t[lo] <= t < t[hi] = t[lo + 1] (one for increasing times): the
       guess or the one after it, as a host's steps move on, else by bisection. */
    lo = *segment;
    if (lo >= 0 && lo + 1 < c->n && c->t[lo] <= t && t < c->t[lo + 1]) {
        hi = lo + 1;
    } else if (lo >= 0 && lo + 2 < c->n && c->t[lo + 1] <= t && t < c->t[lo + 2]) {
        hi = ++lo + 1;
    } else {
        lo = 0;
        hi = c->n - 1;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (c->t[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
    }
    *segment = lo;
    if (c->use_steps) return t == c->t[lo] ? c->v[lo] : c->v[hi];
    if (c->t[hi] == c->t[lo]) return c->v[hi];
    return c->v[lo] + (c->v[hi] - c->v[lo]) * (t - c->t[lo]) / (c->t[hi] - c->t[lo]);
}

void sinew_control_target_name(const char *name, char *buf, size_t n) {
    const char *slash = strrchr(name, '/');
    const char *begin = slash ? slash + 1 : name;
    size_t len = strlen(begin);
    static const char suffix[] = ".excitation";
    const size_t suffix_len = sizeof(suffix) - 1;
    if (n == 0) return;
    if (len > suffix_len && strcmp(begin + len - suffix_len, suffix) == 0) len -= suffix_len;
    if (len > n - 1) len = n - 1;
    memcpy(buf, begin, len);
    buf[len] = '\0';
}

/* ---- Storage tables ---------------------------------------------------------------------- */

/* Splits a line on tabs (or runs of spaces when it has no tab) into at most max fields. */
static int split_fields(char *line, char **fields, int max) {
    int count = 0;
    int tabs = strchr(line, '\t') != NULL;
    char *p = line;
    while (*p != '\0' && count < max) {
        char *end;
        if (!tabs)
            while (*p == ' ') ++p;
        if (*p == '\0') break;
        end = p;
        while (*end != '\0' && *end != (tabs ? '\t' : ' ')) ++end;
        fields[count++] = p;
        if (*end == '\0') break;
        *end = '\0';
        p = end + 1;
    }
    return count;
}

static void trim_line_end(char *s) {
    size_t len = strlen(s);
    while (len > 0 &&
           (s[len - 1] == '\n' || s[len - 1] == '\r' || s[len - 1] == ' ' || s[len - 1] == '\t'))
        s[--len] = '\0';
}

static char *next_line(char **cursor) {
    char *line = *cursor;
    char *nl;
    if (line == NULL || *line == '\0') return NULL;
    nl = strchr(line, '\n');
    if (nl) {
        *nl = '\0';
        *cursor = nl + 1;
    } else {
        *cursor = line + strlen(line);
    }
    trim_line_end(line);
    return line;
}

static int starts_with_time(const char *line) {
    while (*line == ' ' || *line == '\t') ++line;
    return strncmp(line, "time", 4) == 0 && (line[4] == '\t' || line[4] == ' ' || line[4] == 0);
}

int sinew_read_storage(const char *path, sinew_curve_set *out, char *err, size_t n) {
    char *text, *cursor, *line;
    char **labels = NULL;
    int ncols = 0, line_no = 0, rows = 0, cap = 0, i, have_header = 0, in_degrees = 0;
    double *data = NULL; /* row-major, ncols per row (time first) */
    out->n = 0;
    out->curves = NULL;
    out->in_degrees = 0;
    text = slurp(path, err, n);
    if (text == NULL) return -1;
    cursor = text;
    /* Header: up to endheader; a file may also start straight with the label line. */
    while ((line = next_line(&cursor)) != NULL) {
        ++line_no;
        if (strcmp(line, "endheader") == 0) {
            have_header = 1;
            break;
        }
        if (strstr(line, "inDegrees=yes") != NULL) in_degrees = 1;
        if (line_no == 1 && starts_with_time(line)) {
            have_header = 2; /* this line is the label line */
            break;
        }
    }
    if (!have_header) {
        free(text);
        set_err(err, n, "%s: no 'endheader' line and no 'time' label line", path);
        return -1;
    }
    if (have_header == 1) {
        do {
            line = next_line(&cursor);
            ++line_no;
        } while (line != NULL && line[0] == '\0');
    }
    if (line == NULL || !starts_with_time(line)) {
        free(text);
        set_err(err, n, "%s:%d: expected the column label line starting with 'time'", path,
                line_no);
        return -1;
    }
    {
        /* Count the fields first, then split. */
        int tabs = strchr(line, '\t') != NULL;
        const char *p;
        int max = 1;
        for (p = line; *p; ++p)
            if (*p == (tabs ? '\t' : ' ')) ++max;
        labels = (char **)malloc((size_t)max * sizeof(char *));
        if (labels == NULL) {
            free(text);
            set_err(err, n, "%s: out of memory", path);
            return -1;
        }
        ncols = split_fields(line, labels, max);
    }
    if (ncols < 1) {
        free(labels);
        free(text);
        set_err(err, n, "%s:%d: empty label line", path, line_no);
        return -1;
    }
    while ((line = next_line(&cursor)) != NULL) {
        char *p = line;
        ++line_no;
        while (*p == ' ' || *p == '\t') ++p;
        if (*p == '\0') continue;
        if (rows == cap) {
            double *grown;
            cap = cap ? 2 * cap : 64;
            grown = (double *)realloc(data, (size_t)cap * (size_t)ncols * sizeof(double));
            if (grown == NULL) {
                free(data);
                free(labels);
                free(text);
                set_err(err, n, "%s: out of memory", path);
                return -1;
            }
            data = grown;
        }
        for (i = 0; i < ncols; ++i) {
            char *end;
            double value;
            errno = 0;
            value = strtod(p, &end);
            if (end == p) {
                set_err(err, n, "%s:%d: column %d ('%s'): expected a number, got '%.20s'", path,
                        line_no, i + 1, labels[i], p);
                free(data);
                free(labels);
                free(text);
                return -1;
            }
            data[(size_t)rows * (size_t)ncols + (size_t)i] = value;
            p = end;
            while (*p == ' ' || *p == '\t' || *p == ',') ++p;
        }
        if (rows > 0 &&
            data[(size_t)rows * (size_t)ncols] < data[(size_t)(rows - 1) * (size_t)ncols]) {
            set_err(err, n, "%s:%d: time %g is before the previous row's %g", path, line_no,
                    data[(size_t)rows * (size_t)ncols], data[(size_t)(rows - 1) * (size_t)ncols]);
            free(data);
            free(labels);
            free(text);
            return -1;
        }
        ++rows;
    }
    if (rows == 0) {
        set_err(err, n, "%s: the table has no rows", path);
        free(labels);
        free(text);
        return -1;
    }
    for (i = 1; i < ncols; ++i) {
        int r;
        double *t = (double *)malloc((size_t)rows * sizeof(double));
        double *v = (double *)malloc((size_t)rows * sizeof(double));
        char *name = dup_range(labels[i], labels[i] + strlen(labels[i]));
        if (t == NULL || v == NULL || name == NULL || add_curve(out, name, rows, t, v, 0, 0) != 0) {
            free(t);
            free(v);
            free(name);
            sinew_curve_set_free(out);
            free(data);
            free(labels);
            free(text);
            set_err(err, n, "%s: out of memory", path);
            return -1;
        }
        for (r = 0; r < rows; ++r) {
            t[r] = data[(size_t)r * (size_t)ncols];
            v[r] = data[(size_t)r * (size_t)ncols + (size_t)i];
        }
    }
    out->in_degrees = in_degrees;
    free(data);
    free(labels);
    free(text);
    return 0;
}

/* ---- ControlSet XML ---------------------------------------------------------------------- */

/* Blanks out XML comments in place so that the scanner below does not see their content. */
static void blank_comments(char *text) {
    char *p = text;
    while ((p = strstr(p, "<!--")) != NULL) {
        char *end = strstr(p + 4, "-->");
        char *stop = end ? end + 3 : p + strlen(p);
        while (p < stop) {
            if (*p != '\n') *p = ' ';
            ++p;
        }
    }
}

/* Finds the next start tag <name ...> or <name/> (exact element name) in [p, end). */
static char *find_tag(char *p, const char *end, const char *name) {
    size_t len = strlen(name);
    while (p < end && (p = strchr(p, '<')) != NULL && p < end) {
        if (strncmp(p + 1, name, len) == 0) {
            char c = p[1 + len];
            if (c == '>' || c == '/' || isspace((unsigned char)c)) return p;
        }
        ++p;
    }
    return NULL;
}

static char *find_close(char *p, const char *end, const char *name) {
    size_t len = strlen(name);
    while (p < end && (p = strstr(p, "</")) != NULL && p < end) {
        if (strncmp(p + 2, name, len) == 0 && p[2 + len] == '>') return p;
        p += 2;
    }
    return NULL;
}

static int line_of(const char *text, const char *p) {
    int line = 1;
    for (; text < p; ++text)
        if (*text == '\n') ++line;
    return line;
}

/* The text of the first <name>...</name> inside [p, end), trimmed; 0 if absent. */
static int element_text(char *p, char *end, const char *name, char **begin, char **stop) {
    char *open = find_tag(p, end, name);
    char *gt, *close;
    if (open == NULL) return 0;
    gt = strchr(open, '>');
    if (gt == NULL || gt >= end || gt[-1] == '/') return 0;
    close = find_close(gt, end, name);
    if (close == NULL) return 0;
    ++gt;
    while (gt < close && isspace((unsigned char)*gt)) ++gt;
    while (close > gt && isspace((unsigned char)close[-1])) --close;
    *begin = gt;
    *stop = close;
    return 1;
}

static int element_bool(char *p, char *end, const char *name, int fallback) {
    char *b, *e;
    if (!element_text(p, end, name, &b, &e)) return fallback;
    if ((e - b) == 4 && strncmp(b, "true", 4) == 0) return 1;
    if ((e - b) == 5 && strncmp(b, "false", 5) == 0) return 0;
    return fallback;
}

static int parse_number(const char *b, const char *e, double *out) {
    char buf[64];
    char *stop;
    size_t len = (size_t)(e - b);
    if (len == 0 || len >= sizeof buf) return -1;
    memcpy(buf, b, len);
    buf[len] = '\0';
    *out = strtod(buf, &stop);
    return (*stop == '\0' && isfinite(*out)) ? 0 : -1;
}

static char *attribute_name(char *tag, char *tag_end) {
    char *a = strstr(tag, "name=\"");
    char *q;
    if (a == NULL || a >= tag_end) return dup_range(tag, tag); /* "" */
    a += 6;
    q = strchr(a, '"');
    if (q == NULL || q > tag_end) return NULL;
    return dup_range(a, q);
}

static int end_with(const char *s, const char *suffix) {
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

int sinew_read_controls(const char *path, sinew_curve_set *out, char *err, size_t n) {
    char *text, *p, *end, *linear, *constant;
    out->n = 0;
    out->curves = NULL;
    out->in_degrees = 0;
    if (end_with(path, ".sto") || end_with(path, ".mot") || end_with(path, ".STO") ||
        end_with(path, ".MOT"))
        return sinew_read_storage(path, out, err, n);
    text = slurp(path, err, n);
    if (text == NULL) return -1;
    blank_comments(text);
    end = text + strlen(text);
    if (find_tag(text, end, "ControlSet") == NULL) {
        set_err(err, n, "%s: no <ControlSet> element (expected a ControlSet XML or a .sto table)",
                path);
        free(text);
        return -1;
    }
    p = text;
    /* The next element of each kind, searched for again only once p has passed it: a file of
       one kind would otherwise be scanned to its end for the other kind at every element. */
    linear = find_tag(p, end, "ControlLinear");
    constant = find_tag(p, end, "ControlConstant");
    for (;;) {
        int is_linear;
        char *tag, *tag_end, *close, *name;
        if (linear != NULL && linear < p) linear = find_tag(p, end, "ControlLinear");
        if (constant != NULL && constant < p) constant = find_tag(p, end, "ControlConstant");
        if (linear == NULL && constant == NULL) break;
        is_linear = linear != NULL && (constant == NULL || linear < constant);
        tag = is_linear ? linear : constant;
        tag_end = strchr(tag, '>');
        if (tag_end == NULL) break;
        name = attribute_name(tag, tag_end);
        if (name == NULL) {
            set_err(err, n, "%s:%d: unterminated name attribute", path, line_of(text, tag));
            goto fail;
        }
        if (tag_end[-1] == '/') { /* <ControlLinear/>: nothing to read */
            free(name);
            p = tag_end;
            continue;
        }
        close = find_close(tag_end, end, is_linear ? "ControlLinear" : "ControlConstant");
        if (close == NULL) {
            set_err(err, n, "%s:%d: <%s name=\"%s\"> is not closed", path, line_of(text, tag),
                    is_linear ? "ControlLinear" : "ControlConstant", name);
            free(name);
            goto fail;
        }
        if (is_linear) {
            char *nodes_open = find_tag(tag_end, close, "x_nodes");
            char *nodes_close = nodes_open ? find_close(nodes_open, close, "x_nodes") : NULL;
            int count = 0, cap = 0;
            double *t = NULL, *v = NULL;
            char *q = nodes_open;
            int steps = element_bool(tag_end, close, "use_steps", 0);
            int extrapolate = element_bool(tag_end, close, "extrapolate", 1);
            while (nodes_close != NULL &&
                   (q = find_tag(q, nodes_close, "ControlLinearNode")) != NULL) {
                char *node_end = find_close(q, nodes_close, "ControlLinearNode");
                char *tb, *te, *vb, *ve;
                double tv, vv;
                if (node_end == NULL || !element_text(q, node_end, "t", &tb, &te) ||
                    !element_text(q, node_end, "value", &vb, &ve) ||
                    parse_number(tb, te, &tv) != 0 || parse_number(vb, ve, &vv) != 0) {
                    set_err(err, n,
                            "%s:%d: ControlLinear '%s': a ControlLinearNode needs numeric <t> "
                            "and <value>",
                            path, line_of(text, q), name);
                    free(t);
                    free(v);
                    free(name);
                    goto fail;
                }
                if (count > 0 && tv < t[count - 1]) {
                    set_err(err, n, "%s:%d: ControlLinear '%s': node time %g is before %g", path,
                            line_of(text, q), name, tv, t[count - 1]);
                    free(t);
                    free(v);
                    free(name);
                    goto fail;
                }
                if (count == cap) {
                    double *gt, *gv;
                    cap = cap ? 2 * cap : 32;
                    gt = (double *)realloc(t, (size_t)cap * sizeof(double));
                    if (gt != NULL) t = gt;
                    gv = (double *)realloc(v, (size_t)cap * sizeof(double));
                    if (gv != NULL) v = gv;
                    if (gt == NULL || gv == NULL) {
                        set_err(err, n, "%s: out of memory", path);
                        free(t);
                        free(v);
                        free(name);
                        goto fail;
                    }
                }
                t[count] = tv;
                v[count] = vv;
                ++count;
                q = node_end;
            }
            if (count == 0) {
                set_err(err, n, "%s:%d: ControlLinear '%s' has no x_nodes", path,
                        line_of(text, tag), name);
                free(t);
                free(v);
                free(name);
                goto fail;
            }
            if (add_curve(out, name, count, t, v, steps, extrapolate) != 0) {
                set_err(err, n, "%s: out of memory", path);
                free(t);
                free(v);
                free(name);
                goto fail;
            }
        } else {
            char *vb, *ve;
            double value;
            double *t = (double *)malloc(sizeof(double));
            double *v = (double *)malloc(sizeof(double));
            if (!element_text(tag_end, close, "value", &vb, &ve) ||
                parse_number(vb, ve, &value) != 0 || t == NULL || v == NULL) {
                set_err(err, n, "%s:%d: ControlConstant '%s' needs a numeric <value>", path,
                        line_of(text, tag), name);
                free(t);
                free(v);
                free(name);
                goto fail;
            }
            t[0] = 0.0;
            v[0] = value;
            if (add_curve(out, name, 1, t, v, 0, 0) != 0) {
                set_err(err, n, "%s: out of memory", path);
                free(t);
                free(v);
                free(name);
                goto fail;
            }
        }
        p = close;
    }
    free(text);
    if (out->n == 0) {
        set_err(err, n, "%s: the ControlSet has no ControlLinear or ControlConstant", path);
        return -1;
    }
    return 0;
fail:
    free(text);
    sinew_curve_set_free(out);
    return -1;
}
