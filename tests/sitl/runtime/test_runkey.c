/* fc_runkey (sitl/common/fc_runkey.h): the run key read from a descriptor, the tag trailer
 * (vectors from CPython's hashlib.blake2s(channel + b"\0" + payload, digest_size=16,
 * key=bytes(range(32)))), the check by reason. */
#include <string.h>
#include <unistd.h>

#include "fc_runkey.h"
#include "runtime_test.h"

static const uint8_t k_key[FC_RUNKEY_BYTES] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10,
                                               11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21,
                                               22, 23, 24, 25, 26, 27, 28, 29, 30, 31};

static void hex16(const uint8_t t[16], char out[33])
{
    static const char d[] = "0123456789abcdef";
    int i;
    for (i = 0; i < 16; ++i) {
        out[2 * i] = d[t[i] >> 4];
        out[2 * i + 1] = d[t[i] & 15];
    }
    out[32] = '\0';
}

START_TEST(tag_is_hashlib_blake2s_over_channel_nul_payload)
{
    uint8_t t[16], p[68];
    char h[33];
    int i;
    fc_runkey_set(k_key);
    fc_runkey_tag("FCS_TEL", "abc", 3, t);
    hex16(t, h);
    ck_assert_str_eq(h, "a7c8286173ff52ced6ae02520363f2ff");
    for (i = 0; i < 68; ++i) p[i] = (uint8_t)i;
    fc_runkey_tag("FCS_SENSORS_3", p, sizeof p, t);
    hex16(t, h);
    ck_assert_str_eq(h, "88ef45b36b95a9ad25d6471a56c31e7c");
    fc_runkey_set(NULL);
}
END_TEST

START_TEST(check_by_reason)
{
    uint8_t d[68 + FC_RUNKEY_TAG];
    size_t inner = 0, i, bit;
    fc_runkey_set(k_key);
    for (i = 0; i < 68; ++i) d[i] = (uint8_t)i;
    fc_runkey_tag("FCS_SENSORS_3", d, 68, d + 68);
    ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, sizeof d, &inner), FC_RX_OK);
    ck_assert_uint_eq(inner, 68);
    /* every bit of payload and trailer, and the channel, matter */
    for (bit = 0; bit < 8 * sizeof d; ++bit) {
        d[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, sizeof d, &inner), FC_RX_BADTAG);
        d[bit / 8] ^= (uint8_t)(1u << (bit % 8));
    }
    ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_4", d, sizeof d, &inner), FC_RX_BADTAG);
    ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, sizeof d - 1, &inner), FC_RX_BADTAG);
    ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, 15, &inner), FC_RX_NOTAG);
    ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, 0, &inner), FC_RX_NOTAG);
    /* neighbour messages are the swarm key's: not covered, handed on whole */
    ck_assert_int_eq(fc_runkey_check("FCS_NBR_3", d, 10, &inner), FC_RX_OK);
    ck_assert_uint_eq(inner, 10);
    ck_assert(!fc_runkey_covers("FCS_NBR_3") && fc_runkey_covers("FCS_TEL") && fc_runkey_covers("FCS_SHUTDOWN"));
    /* another run's key */
    {
        uint8_t other[FC_RUNKEY_BYTES];
        memcpy(other, k_key, sizeof other);
        other[31] ^= 1u;
        fc_runkey_set(other);
        ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, sizeof d, &inner), FC_RX_BADTAG);
    }
    /* no key: nothing checked */
    fc_runkey_set(NULL);
    ck_assert(!fc_runkey_active());
    ck_assert_int_eq(fc_runkey_check("FCS_SENSORS_3", d, 3, &inner), FC_RX_OK);
    ck_assert_uint_eq(inner, 3);
}
END_TEST

static int key_of_length(size_t n, char *err, size_t errlen)
{
    int fds[2];
    uint8_t b[40];
    memset(b, 7, sizeof b);
    ck_assert_int_eq(pipe(fds), 0);
    ck_assert_int_eq((int)write(fds[1], b, n), (int)n);
    close(fds[1]);
    return fc_runkey_read_fd(fds[0], err, errlen);
}

START_TEST(read_fd_takes_exactly_32_bytes)
{
    char err[256];
    fc_runkey_set(NULL);
    ck_assert_int_eq(key_of_length(31, err, sizeof err), -1);
    ck_assert(strstr(err, "exactly 32 bytes (got fewer)") != NULL);
    ck_assert(!fc_runkey_active());
    ck_assert_int_eq(key_of_length(33, err, sizeof err), -1);
    ck_assert(strstr(err, "(got more)") != NULL);
    ck_assert_int_eq(key_of_length(0, err, sizeof err), -1);
    ck_assert_int_eq(fc_runkey_read_fd(-1, err, sizeof err), -1);
    ck_assert_int_eq(key_of_length(32, err, sizeof err), 0);
    ck_assert(fc_runkey_active());
    ck_assert_int_eq(fc_runkey_fd_arg("7"), 7);
    ck_assert_int_eq(fc_runkey_fd_arg(""), -2);
    ck_assert_int_eq(fc_runkey_fd_arg("x"), -2);
    ck_assert_int_eq(fc_runkey_fd_arg("-1"), -2);
    ck_assert_int_eq(fc_runkey_fd_arg("99999999999"), -2);
    fc_runkey_set(NULL);
}
END_TEST

Suite *runkey_suite(void)
{
    Suite *s = suite_create("runkey");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, tag_is_hashlib_blake2s_over_channel_nul_payload);
    tcase_add_test(tc, check_by_reason);
    tcase_add_test(tc, read_fd_takes_exactly_32_bytes);
    suite_add_tcase(s, tc);
    return s;
}
