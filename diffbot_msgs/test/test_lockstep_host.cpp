// LockstepHost: who serves a guest's queue, and when it goes back (no ROS master: callback queues only).

#include <diffbot_msgs/lockstep_host.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace
{
using diffbot_msgs::LockstepHost;

constexpr double kOwnWait = 10.0;         ///< a guest thread's block on its own queue [s]: longer than any test
constexpr double kDeadline = 5.0;         ///< longest wait for a condition [s]
constexpr auto kPoll = std::chrono::milliseconds(1);

/// A callback that records the thread it ran on.
class Record : public ros::CallbackInterface
{
public:
  explicit Record(std::atomic<std::thread::id>* ran_on) : ran_on_(ran_on) {}
  CallResult call() override
  {
    *ran_on_ = std::this_thread::get_id();
    return Success;
  }

private:
  std::atomic<std::thread::id>* ran_on_;
};

template <typename Condition>
bool waitFor(Condition condition)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(kDeadline);
  while (!condition())
  {
    if (std::chrono::steady_clock::now() > end)
    {
      return false;
    }
    std::this_thread::sleep_for(kPoll);
  }
  return true;
}

/// A guest as the controller nodelet runs it: lend while a host is open, else serve its own queue.
class GuestThread
{
public:
  explicit GuestThread(LockstepHost& host)
    : guest_(host.join(queue_, [this] { ++after_calls_; })), thread_([this] {
      while (!stop_)
      {
        if (guest_->lend())
        {
          ++lends_;
          continue;
        }
        queue_.callAvailable(ros::WallDuration(kOwnWait));
      }
    })
  {
    id_ = thread_.get_id();
  }
  ~GuestThread()
  {
    stop_ = true;
    guest_->interrupt();
    queue_.addCallback(boost::make_shared<Record>(&ignored_));  // ends its own wait
    thread_.join();
  }
  ros::CallbackQueue queue_;
  std::unique_ptr<LockstepHost::Guest> guest_;
  std::atomic<bool> stop_{ false };
  std::atomic<int> lends_{ 0 };
  std::atomic<int> after_calls_{ 0 };
  std::atomic<std::thread::id> ignored_;
  std::thread thread_;
  std::thread::id id_;
};

TEST(LockstepHost, WithoutAnOpenHostTheGuestServesItsOwnQueue)
{
  LockstepHost host;
  GuestThread guest(host);
  std::atomic<std::thread::id> ran_on;
  guest.queue_.addCallback(boost::make_shared<Record>(&ran_on));
  ASSERT_TRUE(waitFor([&] { return ran_on.load() != std::thread::id(); }));
  EXPECT_EQ(ran_on.load(), guest.id_);
  EXPECT_FALSE(host.serveGuests());
  EXPECT_EQ(guest.lends_.load(), 0);
}

TEST(LockstepHost, AnOpenHostServesTheGuestOnItsThreadAndCallsAfter)
{
  LockstepHost host;
  GuestThread guest(host);
  int owner = 0;
  ASSERT_TRUE(host.open(&owner));
  // The guest thread was blocked on its own queue for kOwnWait: open() wakes it to lend.
  ASSERT_TRUE(waitFor([&] { return guest.guest_->lent(); })) << "the guest never lent its queue";
  std::atomic<std::thread::id> ran_on;
  guest.queue_.addCallback(boost::make_shared<Record>(&ran_on));
  EXPECT_TRUE(host.serveGuests());
  EXPECT_EQ(ran_on.load(), std::this_thread::get_id());
  EXPECT_EQ(guest.after_calls_.load(), 1);
  EXPECT_FALSE(host.serveGuests()) << "nothing was queued: nothing ran, after not called";
  EXPECT_EQ(guest.after_calls_.load(), 1);
  host.close(&owner);
}

TEST(LockstepHost, AfterCloseTheGuestServesItsOwnQueueAgain)
{
  LockstepHost host;
  GuestThread guest(host);
  int owner = 0;
  ASSERT_TRUE(host.open(&owner));
  ASSERT_TRUE(waitFor([&] { return guest.guest_->lent(); }));
  std::atomic<std::thread::id> first;
  guest.queue_.addCallback(boost::make_shared<Record>(&first));
  EXPECT_TRUE(host.serveGuests());
  EXPECT_EQ(first.load(), std::this_thread::get_id());
  host.close(&owner);
  EXPECT_FALSE(guest.guest_->lent());
  ASSERT_TRUE(waitFor([&] { return guest.lends_.load() == 1; })) << "lend() did not return at close";
  std::atomic<std::thread::id> second;
  guest.queue_.addCallback(boost::make_shared<Record>(&second));
  ASSERT_TRUE(waitFor([&] { return second.load() != std::thread::id(); }));
  EXPECT_EQ(second.load(), guest.id_);
  EXPECT_FALSE(host.serveGuests());
}

TEST(LockstepHost, OneOwnerAtATime)
{
  LockstepHost host;
  int first = 0;
  int second = 0;
  EXPECT_TRUE(host.open(&first));
  EXPECT_TRUE(host.open(&first));
  EXPECT_FALSE(host.open(&second));
  host.close(&second);  // not the owner: no effect
  EXPECT_FALSE(host.open(&second));
  host.close(&first);
  EXPECT_TRUE(host.open(&second));
  host.close(&second);
}

TEST(LockstepHost, AGuestThatStopsWhileLentLeavesAndIsNoLongerServed)
{
  LockstepHost host;
  int owner = 0;
  ASSERT_TRUE(host.open(&owner));
  {
    GuestThread guest(host);
    ASSERT_TRUE(waitFor([&] { return guest.guest_->lent(); })) << "open() before join(): lent at its first look";
    std::atomic<std::thread::id> ran_on;
    guest.queue_.addCallback(boost::make_shared<Record>(&ran_on));
    EXPECT_TRUE(host.serveGuests());
    guest.queue_.addCallback(boost::make_shared<Record>(&ran_on));  // left queued when it goes
  }  // interrupt() ends its lend; the membership leaves
  EXPECT_FALSE(host.serveGuests());
  host.close(&owner);
}

TEST(LockstepHost, TheProcessHasOneHost)
{
  EXPECT_EQ(&LockstepHost::ofProcess(), &LockstepHost::ofProcess());
}
}  // namespace
