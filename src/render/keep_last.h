#pragma once
// A cache of one: the last value made and the key it was made for. A
// renderer's casters share one (a second caster waits for the first's value);
// while the key stays, as from one frame of a drag to the next, the value is
// not made again.
#include <memory>
#include <mutex>

namespace vol2 {

template <class Key, class Value>
class KeepLast {
 public:
  // make(): the Value for `key`, called only when the key is not the last one
  template <class Make>
  std::shared_ptr<const Value> get(const Key& key, Make make) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!value_ || !(key == key_)) {
      value_ = std::make_shared<const Value>(make());
      key_ = key;
    }
    return value_;
  }

 private:
  std::mutex mutex_;
  Key key_{};
  std::shared_ptr<const Value> value_;
};

}  // namespace vol2
