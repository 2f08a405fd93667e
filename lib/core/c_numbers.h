/* SPDX-License-Identifier: MIT */
/*
 * c_numbers.h - numbers read and written the same whatever the host program's locale. A
 * program that calls setlocale(LC_ALL, "") in a comma-decimal locale changes what strtod()
 * reads and what printf's %g writes ("0,5"); the files of fixed formats libprim reads and
 * writes must not change with it. Between prim__c_numbers_begin() and prim__c_numbers_end()
 * the calling thread converts numbers as the C locale does (uselocale(3)); other threads are
 * untouched. Any thread.
 */
#ifndef PRIM_C_NUMBERS_H
#define PRIM_C_NUMBERS_H

#include <locale.h>

/* Returns the thread's locale before, for prim__c_numbers_end(); (locale_t)0 when the C
 * locale could not be made (out of memory), and then nothing changed. */
locale_t prim__c_numbers_begin(void);

void prim__c_numbers_end(locale_t before);

#endif /* PRIM_C_NUMBERS_H */
