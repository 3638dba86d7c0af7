#pragma once

// One thread for a lockstep period in a nodelet manager: the simulator's thread serves the
// controllers' callback queue while it waits for their commands.
//
// In lockstep at full speed the simulator and the controllers take strict turns: the simulator
// publishes a tick's odometry and waits, the controllers answer it and wait. Two threads gain
// nothing from that, and every turn between them costs wake-ups through the kernel and a lock
// that bounces between two cores: measured with lockstep_bound (the contract's messages alone), a
// fleet of 100 goes from 8× to 28× real time when one thread serves both sides. So while it waits,
// a simulator nodelet in lockstep at full speed (the host) also serves the queue of every
// controller nodelet of the same manager that is in lockstep (a guest), and each guest's own
// thread stands aside meanwhile. A queue is served by one thread at a time, its callbacks in
// order, as before. When the host stops waiting at full speed (it paces, or it ends), each guest's
// own thread takes its queue back.
//
// Nodelets of one manager meet here: the host is one per process (its library is loaded once).

#include <ros/callback_queue.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

namespace diffbot_msgs
{

/**
 * \brief The process's lockstep host: a thread that, while open, serves its guests' callback queues
 *        in its own waits; the guests' threads stand aside meanwhile (see the file comment).
 */
class LockstepHost
{
  struct GuestState;

public:
  /**
   * \brief A guest's membership (RAII): a callback queue normally served by its own thread, lent
   *        to the host while the host is open.
   */
  class Guest
  {
  public:
    ~Guest();
    Guest(const Guest&) = delete;
    Guest& operator=(const Guest&) = delete;

    /**
     * \brief Called by the guest's own thread between two of its waits. While a host is open, lends
     *        the queue to it and blocks until the host closes or interrupt() is called.
     * \return true if the queue was lent (it is the caller's again now), false at once if no host is open
     */
    bool lend();

    /// \brief Makes lend() return soon (the guest stops); safe from any thread.
    void interrupt();

    /// \brief Whether the host serves the queue now (lend() is blocked); safe from any thread.
    bool lent() const;

  private:
    friend class LockstepHost;
    Guest(LockstepHost& host, std::unique_ptr<GuestState> state) : host_(host), state_(std::move(state)) {}
    LockstepHost& host_;
    std::unique_ptr<GuestState> state_;
  };

  /// \brief The host of this process: every nodelet of a manager finds the same one.
  static LockstepHost& ofProcess();

  /**
   * \brief Joins as a guest.
   * \param queue the guest's callback queue (outlives the returned membership)
   * \param after called on the serving thread after the host has served callbacks of the queue
   *        (a controller group sends the commands it holds)
   */
  std::unique_ptr<Guest> join(ros::CallbackQueue& queue, std::function<void()> after);

  /**
   * \brief Opens the host for `owner`: from now on its thread serves the guests in serveGuests().
   *        Wakes each guest's thread so that it lends its queue.
   * \return false if another owner has it open (then that one serves)
   */
  bool open(const void* owner);

  /// \brief Closes it (if `owner` has it open): the guests' own threads take their queues back.
  void close(const void* owner);

  /**
   * \brief From the owner's thread while open: calls the callbacks available in each lent queue,
   *        without waiting, and then that guest's `after`.
   * \return whether any callback ran
   */
  bool serveGuests();

private:
  struct GuestState
  {
    ros::CallbackQueue* queue = nullptr;
    std::function<void()> after;
    bool lent = false;         ///< served by the host now
    bool interrupted = false;  ///< the guest stops
  };

  void leave(GuestState* state);

  mutable std::mutex mutex_;
  std::condition_variable parked_;    ///< lent guests wait here for the host to close
  std::condition_variable released_;  ///< a leaving guest waits here until the host has served it
  const void* owner_ = nullptr;       ///< who has the host open; nullptr: closed
  std::vector<GuestState*> guests_;
  GuestState* serving_ = nullptr;  ///< the guest whose queue the host serves at this moment
  int leaving_ = 0;                ///< guests waiting on released_ [-]
};

}  // namespace diffbot_msgs
