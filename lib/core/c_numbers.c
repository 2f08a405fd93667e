/* SPDX-License-Identifier: MIT */
/*
 * c_numbers.c - the C locale's numbers for the calling thread (see c_numbers.h): one locale
 * object for the process, made on first use.
 */
#include <pthread.h>

#include "c_numbers.h"

static locale_t c_locale;
static pthread_once_t c_locale_once = PTHREAD_ONCE_INIT;

static void
make_c_locale(void)
{
    c_locale = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
}

locale_t
prim__c_numbers_begin(void)
{
    pthread_once(&c_locale_once, make_c_locale);
    return c_locale == (locale_t)0 ? (locale_t)0 : uselocale(c_locale);
}

void
prim__c_numbers_end(locale_t before)
{
    if (before != (locale_t)0)
        uselocale(before);
}
