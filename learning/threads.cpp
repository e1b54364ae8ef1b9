#include "learning/threads.h"

#include <c10/core/GradMode.h>
#include <dlfcn.h>
#include <torch/utils.h>

#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "core/error.h"

namespace dgrl {
namespace {
int threads_ = 1;  // what set_compute_threads set last
}  // namespace

void pin_compute_threads() {
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  setenv("OMP_NUM_THREADS", "1", 0);
  set_compute_threads(1);
}

void set_compute_threads(int n) {
  if (n < 1 || n > 2) throw Error("compute threads: " + std::to_string(n) + " (must be 1 or 2)");
  // libtorch's pool and OpenBLAS's stay at one thread: with both at two on a 2-core VM each spun
  // while the other worked and a 300-300 TD3 update ran 5x slower; OpenBLAS's threads alone ran
  // the bench's updates 1.2x faster but a training run's slower (bench/results/threads.md,
  // cores_1m.md). The second thread is run_pair's.
  using SetThreads = void (*)(int);
  auto blas = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  torch::set_num_threads(1);
  if (blas) blas(1);
  threads_ = n;
}

namespace {

// The helper thread of run_pair: one job at a time, handed over under a mutex. Started on first
// use and kept for the process (detached, so that exit does not wait on it).
class Helper {
 public:
  static Helper& get() {
    static Helper* h = new Helper();  // never destroyed: the thread may outlive static teardown
    return *h;
  }

  void start(const std::function<void()>* job, bool grad_mode) {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = job;
    grad_mode_ = grad_mode;
    error_ = nullptr;
    done_ = false;
    cv_.notify_all();
  }

  std::exception_ptr wait() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return done_; });
    return error_;
  }

 private:
  Helper() {
    std::thread([this] { loop(); }).detach();
  }

  void loop() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      cv_.wait(lock, [this] { return job_ != nullptr; });
      const std::function<void()>* job = job_;
      const bool grad = grad_mode_;
      lock.unlock();
      std::exception_ptr err;
      try {
        c10::AutoGradMode mode(grad);
        (*job)();
      } catch (...) {
        err = std::current_exception();
      }
      lock.lock();
      job_ = nullptr;
      error_ = err;
      done_ = true;
      cv_.notify_all();
    }
  }

  std::mutex mu_;
  std::condition_variable cv_;
  const std::function<void()>* job_ = nullptr;
  bool grad_mode_ = true;
  bool done_ = true;
  std::exception_ptr error_;
};

}  // namespace

void run_pair(const std::function<void()>& a, const std::function<void()>& b) {
  Helper* h = threads_ < 2 ? nullptr : &Helper::get();
  if (h) h->start(&b, c10::GradMode::is_enabled());
  std::exception_ptr err, berr;
  try {
    a();
  } catch (...) {
    err = std::current_exception();
  }
  if (h) {
    berr = h->wait();  // b may hold references to the caller's locals
  } else {
    try {
      b();
    } catch (...) {
      berr = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
  if (berr) std::rethrow_exception(berr);
}

int compute_threads() { return threads_; }

bool blas_is_openblas() { return dlsym(RTLD_DEFAULT, "openblas_get_config") != nullptr; }

}  // namespace dgrl
