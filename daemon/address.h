/* SPDX-License-Identifier: MIT */
/*
 * address.h - a client's address as primd's per-address limits count it: an IPv4 address as
 * it is, an IPv6 address by the /64 it is in (a host is given a whole /64 to pick addresses
 * from, so a share of each address alone would be a share of nothing), an IPv4-mapped IPv6
 * address (::ffff:a.b.c.d) as its IPv4 address. Pure function, any thread.
 */
#ifndef PRIMD_ADDRESS_H
#define PRIMD_ADDRESS_H

#define PRIMD_ADDRESS_MAX 64 /* bytes of a group's text, its NUL included */

/* The group of the numeric address ip ("192.0.2.7", "2001:db8:1:2::5"), as text: the IPv4
 * address, or the /64 ("2001:db8:1:2::/64"). Text that is no address is its own group. */
void primd_address_group(const char *ip, char out[PRIMD_ADDRESS_MAX]);

#endif /* PRIMD_ADDRESS_H */
