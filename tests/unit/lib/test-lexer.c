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
    int rc;
    ASSERT_NEAR(number("12", &rc), 12.0, 0);
    ASSERT_EQ(rc, 0);
    ASSERT_NEAR(number("-1.5e-3", &rc), -1.5e-3, 0);
    ASSERT_EQ(rc, 0);
    ASSERT_NEAR(number("7.62852e-016", &rc), 7.62852e-16, 1e-30);
    ASSERT_EQ(rc, 0);
    number("nan", &rc);
    ASSERT_EQ(rc, PRIM_ENUMERIC);
    number("-inf", &rc);
    ASSERT_EQ(rc, PRIM_ENUMERIC);
    number("1e999", &rc);
    ASSERT_EQ(rc, PRIM_ENUMERIC);
    number("0x10", &rc);
    ASSERT_EQ(rc, PRIM_EFORMAT);
    number("1.2.3", &rc);
    ASSERT_EQ(rc, PRIM_EFORMAT);
    number("abc", &rc);
    ASSERT_EQ(rc, PRIM_EFORMAT);
    /* Underflow to a denormal or zero is a number, not an error. */
    ASSERT_NEAR(number("1e-400", &rc), 0.0, 1e-300);
    ASSERT_EQ(rc, 0);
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
