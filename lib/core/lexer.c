/* SPDX-License-Identifier: MIT */
/*
 * lexer.c - whitespace tokenizer with line numbers (see lexer.h).
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "c_numbers.h"
#include "lexer.h"
#include "private.h"

void
prim__lexer_init(struct prim__lexer *lx, const char *text, size_t len)
{
    lx->p = text;
    lx->end = text + len;
    lx->line = 1;
}

static bool
is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\f' || c == '\v';
}

/* Consumes one line ending at p if there is one: CRLF, LF or a lone CR. */
static bool
eat_newline(struct prim__lexer *lx)
{
    if (lx->p >= lx->end)
        return false;
    if (*lx->p == '\r') {
        lx->p++;
        if (lx->p < lx->end && *lx->p == '\n')
            lx->p++;
        lx->line++;
        return true;
    }
    if (*lx->p == '\n') {
        lx->p++;
        lx->line++;
        return true;
    }
    return false;
}

bool
prim__lexer_more(struct prim__lexer *lx)
{
    for (;;) {
        while (lx->p < lx->end && is_blank(*lx->p))
            lx->p++;
        if (!eat_newline(lx))
            break;
    }
    return lx->p < lx->end;
}

static struct prim__token
take_token(struct prim__lexer *lx)
{
    struct prim__token t = {lx->p, 0, lx->line};
    while (lx->p < lx->end && !is_blank(*lx->p) && *lx->p != '\r' && *lx->p != '\n')
        lx->p++;
    t.len = (size_t)(lx->p - t.s);
    return t;
}

struct prim__token
prim__lexer_next(struct prim__lexer *lx)
{
    if (!prim__lexer_more(lx)) {
        struct prim__token t = {lx->end, 0, lx->line};
        return t;
    }
    return take_token(lx);
}

struct prim__token
prim__lexer_next_on_line(struct prim__lexer *lx)
{
    while (lx->p < lx->end && is_blank(*lx->p))
        lx->p++;
    if (lx->p >= lx->end || *lx->p == '\r' || *lx->p == '\n') {
        struct prim__token t = {lx->p, 0, lx->line};
        return t;
    }
    return take_token(lx);
}

void
prim__lexer_skip_line(struct prim__lexer *lx)
{
    while (lx->p < lx->end && *lx->p != '\r' && *lx->p != '\n')
        lx->p++;
    eat_newline(lx);
}

bool
prim__token_is(struct prim__token t, const char *word)
{
    size_t n = strlen(word);
    return t.len == n && memcmp(t.s, word, n) == 0;
}

bool
prim__token_is_ci(struct prim__token t, const char *word)
{
    size_t n = strlen(word);
    if (t.len != n)
        return false;
    for (size_t i = 0; i < n; i++)
        if (tolower((unsigned char)t.s[i]) != tolower((unsigned char)word[i]))
            return false;
    return true;
}

int
prim__token_double(struct prim__token t, double *out)
{
    char buf[64];
    if (t.len == 0 || t.len >= sizeof(buf))
        return PRIM_EFORMAT;
    memcpy(buf, t.s, t.len);
    buf[t.len] = '\0';
    /* strtod would take "nan", "inf" and hex floats; a mocap file holds only decimals. */
    for (size_t i = 0; i < t.len; i++) {
        char c = buf[i];
        if (!(isdigit((unsigned char)c) || c == '.' || c == '-' || c == '+' || c == 'e' ||
              c == 'E'))
            return (c == 'n' || c == 'N' || c == 'i' || c == 'I') ? PRIM_ENUMERIC : PRIM_EFORMAT;
    }
    char *endp;
    errno = 0;
    locale_t before = prim__c_numbers_begin(); /* a '.' whatever the host's locale */
    double v = strtod(buf, &endp);
    prim__c_numbers_end(before);
    if (endp == buf || *endp != '\0')
        return PRIM_EFORMAT;
    if ((errno == ERANGE && fabs(v) > 1.0) || !isfinite(v))
        return PRIM_ENUMERIC;
    *out = v;
    return 0;
}

const char *
prim__token_quote(struct prim__token t, char *buf, size_t size)
{
    size_t o = 0, i = 0;
    if (size < 8) {
        if (size > 0)
            buf[0] = '\0';
        return buf;
    }
    for (; i < t.len && o + 8 < size; i++) {
        unsigned char c = (unsigned char)t.s[i];
        if (c >= 0x20 && c < 0x7f) {
            buf[o++] = (char)c;
        } else {
            snprintf(buf + o, size - o, "\\x%02x", c);
            o += 4;
        }
    }
    if (i < t.len) {
        memcpy(buf + o, "...", 3);
        o += 3;
    }
    buf[o] = '\0';
    return buf;
}
