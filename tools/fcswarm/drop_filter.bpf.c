/* The kernel-loss filter of `fcswarm run --kernel-loss P` (tools/fcswarm/kernelloss.py):
 * a tc classifier (cls_bpf, direct-action, on the clsact ingress hook of the run's
 * loopback in its own network namespace) that drops every packet with probability
 * DROP_BELOW / 2^32. Built per run with Debian's clang (-target bpf -DDROP_BELOW=N);
 * this kernel has no sch_netem and no gact, so neither netem loss nor a u32 filter
 * with a drop action is available: an eBPF classifier returning TC_ACT_SHOT is. */
#include <linux/bpf.h>
#include <linux/pkt_cls.h>
#include <bpf/bpf_helpers.h>

#ifndef DROP_BELOW
#error "build with -DDROP_BELOW=N: drop a packet when a uniform 32-bit random number is below N"
#endif

SEC("classifier")
int fcswarm_drop(struct __sk_buff *skb)
{
    (void)skb;
    return bpf_get_prandom_u32() < (__u32)DROP_BELOW ? TC_ACT_SHOT : TC_ACT_OK;
}

char _license[] SEC("license") = "GPL";
