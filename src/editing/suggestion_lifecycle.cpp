#include "autosculpt/editing/suggestion_lifecycle.h"

#include <string>

#include "autosculpt/core/error.h"

namespace autosculpt::editing {

std::string_view to_string(SuggestionState s) {
  switch (s) {
    case SuggestionState::None: return "none";
    case SuggestionState::Requested: return "requested";
    case SuggestionState::Shown: return "shown";
    case SuggestionState::Stale: return "stale";
    case SuggestionState::AcceptedPart: return "accepted part";
    case SuggestionState::AcceptedAll: return "accepted all";
    case SuggestionState::Ignored: return "ignored";
  }
  return "?";
}

long SuggestionLifecycle::request() {
  ++counts_.requested;
  state_ = state_ == SuggestionState::Shown || state_ == SuggestionState::Stale ? SuggestionState::Stale
                                                                                 : SuggestionState::Requested;
  return ++generation_;
}

bool SuggestionLifecycle::deliver(long generation) {
  if (generation != generation_) {
    ++counts_.dropped;
    return false;
  }
  ++counts_.shown;
  state_ = SuggestionState::Shown;
  return true;
}

void SuggestionLifecycle::ignore() {
  if (state_ == SuggestionState::Shown || state_ == SuggestionState::Stale) {
    ++counts_.ignored;
    state_ = SuggestionState::Ignored;
  } else if (state_ == SuggestionState::Requested) {
    state_ = SuggestionState::None;  // nothing will be shown for it (an answer may still arrive and be shown)
  }
}

void SuggestionLifecycle::require_shown(const char* what) const {
  if (state_ == SuggestionState::Shown) return;
  throw Error(std::string(what) + ": the suggestion is " + std::string(to_string(state_)) +
              (state_ == SuggestionState::Stale ? " (recomputed for the last change)" : "") +
              "; only a shown suggestion can be accepted");
}

void SuggestionLifecycle::accept_part() {
  require_shown("accept part");
  ++counts_.accepted_part;
  state_ = SuggestionState::AcceptedPart;
}

void SuggestionLifecycle::accept_all() {
  require_shown("accept all");
  ++counts_.accepted_all;
  state_ = SuggestionState::AcceptedAll;
}

}  // namespace autosculpt::editing
