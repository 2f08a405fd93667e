/* SPDX-License-Identifier: MIT */
/*
 * test-lexer.c - tokens and line numbers across LF, CRLF and lone CR, and strict numbers.
 */
#include "harness.h"
#include "lexer.h"
#include "private.h"

static void
test_mixed_line_endings(void)
{
    const char text[] = "a b\r\nc\nd\r\re \xfc\n";
    struct prim__lexer lx;
    prim__lexer_init(&lx, text, sizeof(text) - 1);
    const char *want[] = {"a", "b", "c", "d", "e", "\xfc"};
    const long lines[] = {1, 1, 2, 3, 5, 5};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(want); i++) {
        struct prim__token t = prim__lexer_next(&lx);
        ASSERT(prim__token_is(t, want[i]));
        ASSERT_EQ(t.line, lines[i]);
    }
    ASSERT_EQ(prim__lexer_next(&lx).len, 0);
}

static void
test_on_line(void)
{
    const char text[] = "x 1 2\r\ny";
    struct prim__lexer lx;
    prim__lexer_init(&lx, text, sizeof(text) - 1);
    ASSERT(prim__token_is(prim__lexer_next(&lx), "x"));
    ASSERT(prim__token_is(prim__lexer_next_on_line(&lx), "1"));
    ASSERT(prim__token_is(prim__lexer_next_on_line(&lx), "2"));
    ASSERT_EQ(prim__lexer_next_on_line(&lx).len, 0);
    ASSERT_EQ(prim__lexer_next_on_line(&lx).len, 0);
    struct prim__token t = prim__lexer_next(&lx);
    ASSERT(prim__token_is(t, "y"));
    ASSERT_EQ(t.line, 2);
}

static double
number(const char *s, int *rc)
{
    struct prim__token t = {s, strlen(s), 1};
    double v = -12345.0;
    *rc = prim__token_double(t, &v);
    return v;
}

static void
test_numbers(void)
{
    /* Strict numbers, and what the lexer says of text that is none. */
    static const struct {
        const char *text;
        double value, tol;
    } good[] = {
        {"12", 12.0, 0},
        {"-1.5e-3", -1.5e-3, 0},
        {"7.62852e-016", 7.62852e-16, 1e-30},
        {"1e-400", 0.0, 1e-300}, /* underflow to a denormal or zero is a number */
    };
    static const struct {
        const char *text;
        int rc;
    } bad[] = {
        {"nan", PRIM_ENUMERIC}, {"-inf", PRIM_ENUMERIC}, {"1e999", PRIM_ENUMERIC},
        {"0x10", PRIM_EFORMAT}, {"1.2.3", PRIM_EFORMAT}, {"abc", PRIM_EFORMAT},
    };
    int rc;
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(good); i++) {
        double v = number(good[i].text, &rc);
        if (rc != 0)
            FAIL("\"%s\": status %d, expected 0", good[i].text, rc);
        ASSERT_NEAR(v, good[i].value, good[i].tol);
    }
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(bad); i++) {
        number(bad[i].text, &rc);
        if (rc != bad[i].rc)
            FAIL("\"%s\": status %d, expected %d", bad[i].text, rc, bad[i].rc);
    }
}

static void
test_quote(void)
{
    char buf[16];
    struct prim__token t = {"ab\x01", 3, 1};
    ASSERT_STR_EQ(prim__token_quote(t, buf, sizeof(buf)), "ab\\x01");
    struct prim__token longer = {"abcdefghijklmnopqrstuvwxyz", 26, 1};
    prim__token_quote(longer, buf, sizeof(buf));
    ASSERT(strlen(buf) < sizeof(buf));
    ASSERT(strstr(buf, "...") != NULL);
}

int
main(void)
{
    RUN(test_mixed_line_endings);
    RUN(test_on_line);
    RUN(test_numbers);
    RUN(test_quote);
    return 0;
}
