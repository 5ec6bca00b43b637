/* The C tests' reader of the reference vectors in vectors/ (written by
 * vectors/generate.py): lines starting with '#' are comments, every other non-blank line
 * is one row of whitespace-separated numbers ("inf" allowed). Test-only code: stdio, and
 * the table is caller-owned (make it static, it is large). */
#ifndef SNAPFF_TEST_VECTORS_H
#define SNAPFF_TEST_VECTORS_H

#include <stdio.h>
#include <stdlib.h>

#define VEC_MAX_ROWS 2048
#define VEC_MAX_COLS 16

typedef struct vec_table {
    int rows, cols;
    double v[VEC_MAX_ROWS][VEC_MAX_COLS];
} vec_table;

/* Read dir/name into *t, every row with exactly `cols` numbers. Returns the number of rows,
 * or -1 after printing why (missing file, a malformed or too long line, too many rows). */
static int vec_read(vec_table *t, const char *dir, const char *name, int cols)
{
    char path[1024], line[4096];
    FILE *fp;
    int lineno = 0;
    t->rows = 0;
    t->cols = cols;
    if (cols < 1 || cols > VEC_MAX_COLS) return -1;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    fp = fopen(path, "r");
    if (fp == NULL) {
        printf("cannot open %s\n", path);
        return -1;
    }
    while (fgets(line, sizeof line, fp) != NULL) {
        char *p = line, *end;
        int n = 0;
        ++lineno;
        while (*p == ' ' || *p == '\t') ++p;
        if (*p == '#' || *p == '\n' || *p == '\r' || *p == '\0') continue;
        if (t->rows == VEC_MAX_ROWS) {
            printf("%s: more than %d rows\n", path, VEC_MAX_ROWS);
            fclose(fp);
            return -1;
        }
        for (;;) {
            const double x = strtod(p, &end);
            if (end == p) break;
            if (n < VEC_MAX_COLS) t->v[t->rows][n] = x;
            ++n;
            p = end;
        }
        while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
        if (n != cols || (*p != '\n' && *p != '\0')) {
            printf("%s:%d: expected %d numbers on a line (of < %d characters)\n", path, lineno,
                   cols, (int)sizeof line);
            fclose(fp);
            return -1;
        }
        ++t->rows;
    }
    fclose(fp);
    return t->rows;
}

#endif
