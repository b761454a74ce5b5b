/*
 * buscount GROUP:PORT [GROUP:PORT ...]: counts the UDP datagrams sent to each group,
 * i.e. what any one process that joins that LCM udpm group receives (each socket with
 * IP_MULTICAST_ALL = 0, as fc_udpm's: the UAVs' groups of a class share a port), until
 * SIGINT or SIGTERM; then prints one line "GROUP:PORT COUNT BYTES" per group. Part of
 * `make bench-bus`.
 * Prints "ready" on stderr once every socket has joined.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define MAX_PORTS 2048

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

int main(int argc, char **argv)
{
    static struct pollfd fds[MAX_PORTS];
    static long long count[MAX_PORTS], bytes[MAX_PORTS];
    static int ports[MAX_PORTS];
    static char buf[65536];
    struct ip_mreq mreq;
    struct sigaction sa;
    int n = 0, i;

    if (argc < 2 || argc - 1 > MAX_PORTS) {
        fprintf(stderr, "usage: buscount GROUP:PORT [GROUP:PORT ...]\n");
        return 2;
    }
    for (i = 1; i < argc; ++i, ++n) {
        struct sockaddr_in a;
        int one = 1, zero = 0, rcvbuf = 8 << 20;
        char addr[32];
        const char *colon = strrchr(argv[i], ':');
        int s;
        if (colon == NULL || (size_t)(colon - argv[i]) >= sizeof addr) {
            fprintf(stderr, "buscount: %s: expected GROUP:PORT\n", argv[i]);
            return 2;
        }
        memcpy(addr, argv[i], (size_t)(colon - argv[i]));
        addr[colon - argv[i]] = '\0';
        memset(&mreq, 0, sizeof mreq);
        if (inet_pton(AF_INET, addr, &mreq.imr_multiaddr) != 1) {
            fprintf(stderr, "buscount: %s: bad group %s\n", argv[i], addr);
            return 2;
        }
        mreq.imr_interface.s_addr = htonl(INADDR_ANY);
        ports[n] = atoi(colon + 1);
        s = socket(AF_INET, SOCK_DGRAM, 0);
        if (s < 0) {
            perror("socket");
            return 1;
        }
        (void)setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
#ifdef SO_REUSEPORT
        (void)setsockopt(s, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one);
#endif
        (void)setsockopt(s, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
        memset(&a, 0, sizeof a);
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_ANY);
        a.sin_port = htons((unsigned short)ports[n]);
        if (bind(s, (struct sockaddr *)&a, sizeof a) != 0) {
            perror("bind");
            return 1;
        }
        if (setsockopt(s, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) {
            perror("IP_ADD_MEMBERSHIP");
            return 1;
        }
        if (setsockopt(s, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero) != 0) {
            perror("IP_MULTICAST_ALL");
            return 1;
        }
        fds[n].fd = s;
        fds[n].events = POLLIN;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    (void)sigaction(SIGINT, &sa, NULL);
    (void)sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "ready\n");
    while (!g_stop) {
        int rc = poll(fds, (nfds_t)n, 200);
        if (rc < 0 && errno != EINTR) {
            perror("poll");
            return 1;
        }
        for (i = 0; rc > 0 && i < n; ++i) {
            if (fds[i].revents & POLLIN) {
                ssize_t len;
                while ((len = recv(fds[i].fd, buf, sizeof buf, MSG_DONTWAIT)) >= 0) {
                    ++count[i];
                    bytes[i] += len;
                }
            }
        }
    }
    for (i = 0; i < n; ++i) {
        printf("%s %lld %lld\n", argv[i + 1], count[i], bytes[i]);
    }
    return 0;
}
