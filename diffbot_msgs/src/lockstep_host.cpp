#include <diffbot_msgs/lockstep_host.h>

#include <algorithm>

namespace diffbot_msgs
{
namespace
{
/// Put on a guest's queue to end its thread's wait, so that the thread comes to lend the queue.
class WakeUp : public ros::CallbackInterface
{
public:
  CallResult call() override { return Success; }
};
}  // namespace

LockstepHost& LockstepHost::ofProcess()
{
  // One per process: this library is loaded once however many nodelet libraries link it.
  static LockstepHost host;
  return host;
}

std::unique_ptr<LockstepHost::Guest> LockstepHost::join(ros::CallbackQueue& queue, std::function<void()> after)
{
  auto state = std::make_unique<GuestState>();
  state->queue = &queue;
  state->after = std::move(after);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    guests_.push_back(state.get());
  }
  return std::unique_ptr<Guest>(new Guest(*this, std::move(state)));
}

bool LockstepHost::open(const void* owner)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (owner_ != nullptr)
  {
    return owner_ == owner;
  }
  owner_ = owner;
  for (GuestState* guest : guests_)
  {
    guest->queue->addCallback(boost::make_shared<WakeUp>());
  }
  return true;
}

void LockstepHost::close(const void* owner)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (owner_ != owner)
  {
    return;
  }
  owner_ = nullptr;
  for (GuestState* guest : guests_)
  {
    guest->lent = false;
  }
  parked_.notify_all();
}

bool LockstepHost::serveGuests()
{
  bool ran = false;
  std::unique_lock<std::mutex> lock(mutex_);
  for (size_t k = 0; k < guests_.size(); ++k)
  {
    GuestState* guest = guests_[k];
    if (!guest->lent || guest->queue->isEmpty())
    {
      continue;
    }
    serving_ = guest;
    lock.unlock();
    guest->queue->callAvailable();
    guest->after();
    ran = true;
    lock.lock();
    serving_ = nullptr;
    if (leaving_ > 0)
    {
      released_.notify_all();
    }
  }
  return ran;
}

void LockstepHost::leave(GuestState* state)
{
  std::unique_lock<std::mutex> lock(mutex_);
  guests_.erase(std::remove(guests_.begin(), guests_.end(), state), guests_.end());
  state->lent = false;
  ++leaving_;
  released_.wait(lock, [this, state] { return serving_ != state; });
  --leaving_;
}

bool LockstepHost::Guest::lend()
{
  LockstepHost& host = host_;
  GuestState* state = state_.get();
  std::unique_lock<std::mutex> lock(host.mutex_);
  if (host.owner_ == nullptr || state->interrupted)
  {
    return false;
  }
  state->lent = true;
  host.parked_.wait(lock, [state] { return !state->lent || state->interrupted; });
  // Ours again once the host has finished a service of it that may be under way.
  state->lent = false;
  ++host.leaving_;
  host.released_.wait(lock, [&host, state] { return host.serving_ != state; });
  --host.leaving_;
  return true;
}

void LockstepHost::Guest::interrupt()
{
  std::lock_guard<std::mutex> lock(host_.mutex_);
  state_->interrupted = true;
  host_.parked_.notify_all();
}

bool LockstepHost::Guest::lent() const
{
  std::lock_guard<std::mutex> lock(host_.mutex_);
  return state_->lent;
}

LockstepHost::Guest::~Guest()
{
  host_.leave(state_.get());
}

}  // namespace diffbot_msgs
