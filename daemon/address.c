/* SPDX-License-Identifier: MIT */
/*
 * address.c - clients' addresses grouped for the per-address limits (see address.h).
 */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>

#include "address.h"

void
primd_address_group(const char *ip, char out[PRIMD_ADDRESS_MAX])
{
    struct in6_addr a6;
    struct in_addr a4;
    char text[INET6_ADDRSTRLEN];
    if (inet_pton(AF_INET6, ip, &a6) == 1) {
        if (IN6_IS_ADDR_V4MAPPED(&a6)) {
            memcpy(&a4, &a6.s6_addr[12], sizeof(a4));
            inet_ntop(AF_INET, &a4, out, PRIMD_ADDRESS_MAX);
            return;
        }
        memset(&a6.s6_addr[8], 0, 8);
        inet_ntop(AF_INET6, &a6, text, sizeof(text));
        snprintf(out, PRIMD_ADDRESS_MAX, "%s/64", text);
    } else if (inet_pton(AF_INET, ip, &a4) == 1) {
        inet_ntop(AF_INET, &a4, out, PRIMD_ADDRESS_MAX);
    } else {
        snprintf(out, PRIMD_ADDRESS_MAX, "%s", ip);
    }
}
