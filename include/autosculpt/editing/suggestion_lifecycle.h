#pragma once
// SuggestionLifecycle: where the suggestion a host shows stands, as an
// explicit state with checked transitions, so that "accept" can only act on
// a suggestion computed for the document as it is now.
//
//                request()                deliver(g == generation())
//   None ───────────────► Requested ───────────────────────────► Shown
//                                                                 │ │ │
//          request() (the document changed: recomputing) ◄────────┘ │ │
//   Stale ◄──────────────────────────────────────────────────────── ┘ │
//     │ deliver(newest) ► Shown        accept_part() ► AcceptedPart   │
//     │                                accept_all()  ► AcceptedAll ◄──┘
//     └ ignore() ► Ignored  (Shown too: the user moved on without accepting)
//
// Results carry the generation of the request they answer; deliver() of an
// older generation is dropped (it was computed for a document that changed
// since). accept_part() / accept_all() throw Error unless the state is Shown:
// a Stale suggestion (still drawn while its replacement is computed) cannot
// be accepted.
#include <string_view>

namespace autosculpt::editing {

enum class SuggestionState { None, Requested, Shown, Stale, AcceptedPart, AcceptedAll, Ignored };

std::string_view to_string(SuggestionState s);

class SuggestionLifecycle {
public:
  SuggestionState state() const { return state_; }
  /// The generation of the newest request (0 before any).
  long generation() const { return generation_; }
  bool can_accept() const { return state_ == SuggestionState::Shown; }

  /// A new request for the document as it is now; returns its generation.
  /// A Shown suggestion becomes Stale (it stays drawn until the answer comes).
  long request();
  /// The answer to request `generation` arrived: Shown (true) when it is the
  /// newest request, else dropped (false, state unchanged).
  bool deliver(long generation);
  /// The suggestion is no longer drawn, not accepted (frame or tool changed):
  /// Shown or Stale become Ignored, Requested becomes None.
  void ignore();
  /// The user accepted some / all of it. Throws Error unless Shown.
  void accept_part();
  void accept_all();

  /// How often each happened (for a host's statistics and the tests).
  struct Counts {
    long requested = 0, shown = 0, dropped = 0, accepted_part = 0, accepted_all = 0, ignored = 0;
  };
  const Counts& counts() const { return counts_; }

private:
  SuggestionState state_ = SuggestionState::None;
  long generation_ = 0;
  Counts counts_;
  void require_shown(const char* what) const;
};

}  // namespace autosculpt::editing
