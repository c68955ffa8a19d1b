// The live handles of the C ABI: every sinew_model and sinew_instance the library has handed out
// and not yet freed. Entry points look a handle up before touching it, so a double free or a
// call on a freed handle is answered without reading freed memory. This is per-process
// bookkeeping of addresses (no model state); lookups take a shared lock, so threads that use
// their own instances do not wait for each other. A freed address that the allocator hands to
// a later object of the same kind is live again: the registry cannot tell the two apart.
#pragma once
#include <mutex>
#include <shared_mutex>
#include <unordered_set>

namespace sinew::abi {

class HandleRegistry {
  public:
    void add(const void *handle) {
        std::unique_lock<std::shared_mutex> lock(mutex_);
        live_.insert(handle);
    }
    // Whether the handle was live (then it no longer is).
    bool remove(const void *handle) {
        std::unique_lock<std::shared_mutex> lock(mutex_);
        return live_.erase(handle) == 1;
    }
    bool live(const void *handle) const {
        if (!handle) return false;
        std::shared_lock<std::shared_mutex> lock(mutex_);
        return live_.count(handle) == 1;
    }

  private:
    mutable std::shared_mutex mutex_;
    std::unordered_set<const void *> live_;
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
