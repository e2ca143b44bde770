// Three stages on three threads (read, work, write), items handed on in order through
// bounded queues, so decoding the next image and encoding the last overlap the warp.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

namespace ewa_cli {

// A bounded queue between two stages. close(): no more items (pop drains, then fails);
// cancel(): stop now (push and pop fail at once).
template <typename T>
class Channel {
  public:
    explicit Channel(size_t capacity) : capacity_(capacity) {}

    bool push(T item) {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return cancelled_ || items_.size() < capacity_; });
        if (cancelled_) return false;
        items_.push_back(std::move(item));
        changed_.notify_all();
        return true;
    }
    bool pop(T& item) {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return cancelled_ || closed_ || !items_.empty(); });
        if (cancelled_ || items_.empty()) return false;
        item = std::move(items_.front());
        items_.pop_front();
        changed_.notify_all();
        return true;
    }
    void close() { set(closed_); }
    void cancel() { set(cancelled_); }

  private:
    void set(bool& flag) {
        std::lock_guard<std::mutex> lock(mutex_);
        flag = true;
        changed_.notify_all();
    }
    const size_t capacity_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<T> items_;
    bool closed_ = false, cancelled_ = false;
};

// read(Item&) fills the next item and returns false at the end; work(Item&) and write(Item&)
// take each item in order. An exception in any stage stops all three and is rethrown here
// (the first one); per-item failures a stage can survive are the stages' to record in the item.
template <typename Item, typename Read, typename Work, typename Write>
void runPipeline(Read read, Work work, Write write, size_t depth = 2) {
    Channel<Item> to_work(depth), to_write(depth);
    std::mutex error_mutex;
    std::exception_ptr error;
    auto fail = [&] {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        to_work.cancel();
        to_write.cancel();
    };
    std::thread reader([&] {
        try {
            for (Item item; read(item); item = Item()) {
                if (!to_work.push(std::move(item))) break;
            }
        } catch (...) {
            fail();
        }
        to_work.close();
    });
    std::thread writer([&] {
        try {
            for (Item item; to_write.pop(item);) write(item);
        } catch (...) {
            fail();
        }
    });
    try {
        for (Item item; to_work.pop(item);) {
            work(item);
            if (!to_write.push(std::move(item))) break;
        }
    } catch (...) {
        fail();
    }
    to_write.close();
    reader.join();
    writer.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace ewa_cli
