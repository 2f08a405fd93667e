/* SPDX-License-Identifier: MIT */
/*
 * test-address.c - primd_address_group: IPv4 addresses stand alone, IPv6 ones are grouped by
 * their /64 (two addresses of one /64 are one group, of two /64s two), an IPv4-mapped address
 * is its IPv4 address, and text that is no address is its own group.
 */
#include "address.h"
#include "harness.h"

static void
check_group(const char *ip, const char *want)
{
    char got[PRIMD_ADDRESS_MAX];
    primd_address_group(ip, got);
    ASSERT_STR_EQ(got, want);
}

static void
test_groups(void)
{
    check_group("192.0.2.7", "192.0.2.7");
    check_group("127.0.0.2", "127.0.0.2");
    check_group("2001:db8:1:2::5", "2001:db8:1:2::/64");
    check_group("2001:db8:1:2:ffff:ffff:ffff:ffff", "2001:db8:1:2::/64");
    check_group("2001:db8:1:3::5", "2001:db8:1:3::/64");
    check_group("2001:DB8:0001:0002:0:0:0:1", "2001:db8:1:2::/64");
    check_group("::1", "::/64");
    check_group("::ffff:192.0.2.7", "192.0.2.7");
    check_group("", "");
    check_group("not an address", "not an address");
}

int
main(void)
{
    RUN(test_groups);
    return 0;
}
