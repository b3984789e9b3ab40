#pragma once
/// A minimal parallel loop for independent work items (per part, per pair).
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace shapeblend {

/// Calls body(i) for i in [0, count) on up to std::thread::hardware_concurrency() threads (the
/// caller's included). Items must be independent; the first exception is rethrown after all
/// threads stop. Never call back into Python or Blender from `body`: it may run on other threads.
template <typename Body>
void parallel_for(int count, const Body& body) {
    const int threads = std::min<int>(count, std::max(1u, std::thread::hardware_concurrency()));
    if (threads <= 1) {
        for (int i = 0; i < count; ++i) body(i);
        return;
    }
    std::atomic<int> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    const auto work = [&] {
        for (int i; (i = next.fetch_add(1)) < count;) {
            try {
                body(i);
            } catch (...) {
                const std::lock_guard lock(error_mutex);
                if (!error) error = std::current_exception();
                next = count;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& thread : pool) thread.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace shapeblend
