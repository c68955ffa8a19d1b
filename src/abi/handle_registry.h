// The live handles of the C ABI: every sinew_model and sinew_instance the library has handed out
// and not yet freed. Entry points look a handle up before touching it, so a double free or a
// call on a freed handle is answered without reading freed memory. This is per-process
// bookkeeping of addresses (no model state). The set is split into shards by address, each
// with its own mutex: a lookup costs about 20 ns (a shared_mutex cost 60 ns), and threads that
// use their own instances rarely meet on one lock. A freed address that the allocator hands to
// a later object of the same kind is live again: the registry cannot tell the two apart.
#pragma once
#include <array>
#include <cstdint>
#include <mutex>
#include <unordered_set>

namespace sinew::abi {

class HandleRegistry {
  public:
    void add(const void *handle) {
        Shard &s = shard(handle);
        std::lock_guard<std::mutex> lock(s.mutex);
        s.live.insert(handle);
    }
    // Whether the handle was live (then it no longer is).
    bool remove(const void *handle) {
        if (!handle) return false;
        Shard &s = shard(handle);
        std::lock_guard<std::mutex> lock(s.mutex);
        return s.live.erase(handle) == 1;
    }
    bool live(const void *handle) const {
        if (!handle) return false;
        Shard &s = shard(handle);
        std::lock_guard<std::mutex> lock(s.mutex);
        return s.live.count(handle) == 1;
    }

  private:
    struct Shard {
        std::mutex mutex;
        std::unordered_set<const void *> live;
    };
    Shard &shard(const void *handle) const {
        // Heap blocks are 16-byte aligned: the bits above those pick the shard.
        const auto address = reinterpret_cast<std::uintptr_t>(handle);
        return shards_[(address >> 4) % shards_.size()];
    }
    mutable std::array<Shard, 16> shards_;
};

// One registry per kind, so a model passed as an instance is not taken for one. Never
// destroyed: a host may free handles from its own static destructors.
inline HandleRegistry &live_models() {
    static HandleRegistry *registry = new HandleRegistry;
    return *registry;
}
inline HandleRegistry &live_instances() {
    static HandleRegistry *registry = new HandleRegistry;
    return *registry;
}

}  // namespace sinew::abi
