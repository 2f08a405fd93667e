/* SPDX-License-Identifier: MIT */
/*
 * lexer.h - whitespace-separated tokens of a text file held in memory, with line numbers.
 *
 * Shared by the BVH and Acclaim parsers. Accepts LF, CRLF and lone CR line endings mixed in
 * one file, and any bytes (Latin-1 included) inside tokens; a NUL byte ends nothing, it is
 * just a byte. Tokens are views into the text, never copied.
 */
#ifndef PRIM_LEXER_H
#define PRIM_LEXER_H

#include <stdbool.h>
#include <stddef.h>

struct prim__token {
    const char *s; /* borrowed, not NUL-terminated */
    size_t len;    /* 0 at end of input */
    long line;     /* 1-based line of the token */
};

struct prim__lexer {
    const char *p;   /* next byte */
    const char *end; /* one past the last byte */
    long line;       /* line of *p */
};

void prim__lexer_init(struct prim__lexer *lx, const char *text, size_t len);

/* The next token on any line; len 0 at end of input. */
struct prim__token prim__lexer_next(struct prim__lexer *lx);

/* The next token only if it is on the current line, else len 0 (the lexer does not move). */
struct prim__token prim__lexer_next_on_line(struct prim__lexer *lx);

/* Skips the rest of the current line, including its line ending. */
void prim__lexer_skip_line(struct prim__lexer *lx);

/* Skips blank space and line endings; true if input remains. */
bool prim__lexer_more(struct prim__lexer *lx);

/* Whether the token spells `word` exactly (or, for _ci, in any letter case). */
bool prim__token_is(struct prim__token t, const char *word);
bool prim__token_is_ci(struct prim__token t, const char *word);

/*
 * Parses a whole token as a decimal number ("12", "-1.5e-3"). Returns 0, PRIM_EFORMAT when
 * it is not a number at all, PRIM_ENUMERIC for "nan", "inf" and values that overflow.
 */
int prim__token_double(struct prim__token t, double *out);

/* Writes the token into buf as a printable C string for error messages (cut, escaped). */
const char *prim__token_quote(struct prim__token t, char *buf, size_t size);

#endif /* PRIM_LEXER_H */
