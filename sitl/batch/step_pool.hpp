// StepPool: the batch's parallel phases (sitl/batch/batch.cpp). run(fn) calls fn(part)
// for every part 0 .. parts() - 1, part 0 on the calling thread and the others on
// threads of their own, and returns when all have returned. Which thread runs a part
// never changes what it computes: the batch gives each part a fixed set of UAVs whose
// state no other part touches, so the run is bit-identical for any number of parts.
//
// The hand-over at both ends spins briefly and then sleeps on a condition variable (a
// phase lasts tens of microseconds), so a thread that waits on a loaded machine gives
// its core away instead of burning it.
#ifndef FCSWARM_STEP_POOL_HPP
#define FCSWARM_STEP_POOL_HPP

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FCSWARM_CPU_RELAX() _mm_pause()
#else
#define FCSWARM_CPU_RELAX() ((void)0)
#endif

namespace fcswarm {

class StepPool {
public:
    // Polls of the shared counter before sleeping (a few microseconds of pause
    // instructions). Longer spins cost CPU and no wall time here: at 2000 polls a
    // 50 s cubic run with --threads 2 took 1.8x the CPU of one thread on this loaded
    // 2-core machine, at 50 polls 1.2-1.3x (user + system time).
    static constexpr int kSpin = 50;

    explicit StepPool(int parts) : parts_(parts < 1 ? 1 : parts)
    {
        for (int p = 1; p < parts_; ++p) threads_.emplace_back([this, p] { work(p); });
    }
    ~StepPool()
    {
        {
            std::lock_guard<std::mutex> lk(m_);
            stop_ = true;
            gen_.fetch_add(1, std::memory_order_release);
        }
        go_.notify_all();
        for (std::thread& t : threads_) t.join();
    }
    StepPool(const StepPool&) = delete;
    StepPool& operator=(const StepPool&) = delete;

    int parts() const { return parts_; }

    template <class F>
    void run(F& fn)
    {
        if (parts_ == 1) {
            fn(0);
            return;
        }
        fn_ = [](void* ctx, int part) { (*static_cast<F*>(ctx))(part); };
        ctx_ = &fn;
        pending_.store(parts_ - 1, std::memory_order_relaxed);
        {
            std::lock_guard<std::mutex> lk(m_);
            gen_.fetch_add(1, std::memory_order_release);
        }
        go_.notify_all();
        fn(0);
        for (int s = 0; pending_.load(std::memory_order_acquire) != 0; ++s) {
            if (s < kSpin) {
                FCSWARM_CPU_RELAX();
                continue;
            }
            std::unique_lock<std::mutex> lk(m_);
            done_.wait(lk, [this] { return pending_.load(std::memory_order_acquire) == 0; });
            break;
        }
    }

private:
    void work(int part)
    {
        std::uint64_t seen = 0;
        for (;;) {
            std::uint64_t g;
            for (int s = 0; (g = gen_.load(std::memory_order_acquire)) == seen; ++s) {
                if (s < kSpin) {
                    FCSWARM_CPU_RELAX();
                    continue;
                }
                std::unique_lock<std::mutex> lk(m_);
                go_.wait(lk, [&] { return gen_.load(std::memory_order_acquire) != seen; });
            }
            seen = g;
            if (stop_) return;
            fn_(ctx_, part);
            if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
                std::lock_guard<std::mutex> lk(m_);
                done_.notify_one();
            }
        }
    }

    const int parts_;
    std::vector<std::thread> threads_;
    std::mutex m_;
    std::condition_variable go_, done_;
    std::atomic<std::uint64_t> gen_{0};
    std::atomic<int> pending_{0};
    bool stop_ = false;  // written under m_ before gen_ advances; read after gen_ is seen
    void (*fn_)(void*, int) = nullptr;
    void* ctx_ = nullptr;
};

}  // namespace fcswarm

#endif
