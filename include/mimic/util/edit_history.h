#pragma once
// EditCommand<State> and EditHistory<State>: the undo/redo stack that the mask editor
// (mask_edit.h) and the curve editor (curve_edit.h) share.
//
// A command's apply() validates against the current state and either changes it completely or
// not at all (returning an Error); revert() restores exactly, bit for bit, the state before
// apply(). The history runs commands and keeps the undo and redo stacks: a command that fails
// changes nothing and is dropped, a new command clears the redo stack. Redo re-applies a
// command to the exact state it succeeded on before, so it succeeds again (asserted). The
// history does not own the state: the caller keeps it alive at a fixed address.

#include <cassert>
#include <memory>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic {

template <class State>
class EditCommand {
 public:
  virtual ~EditCommand() = default;
  virtual Status apply(State& state) = 0;
  virtual void revert(State& state) = 0;
  virtual std::string label() const = 0;
};

template <class State>
class EditHistory {
 public:
  using Command = EditCommand<State>;

  explicit EditHistory(State* state) : state_(state) { assert(state); }

  // Applies the command; on error nothing changes and the command is dropped.
  Status execute(std::unique_ptr<Command> command) {
    assert(command);
    if (Status st = command->apply(*state_); !st) return st;
    undo_.push_back(std::move(command));
    redo_.clear();
    return {};
  }
  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  bool undo() {
    if (undo_.empty()) return false;
    undo_.back()->revert(*state_);
    redo_.push_back(std::move(undo_.back()));
    undo_.pop_back();
    return true;
  }
  bool redo() {
    if (redo_.empty()) return false;
    Status st = redo_.back()->apply(*state_);
    assert(st.ok());
    (void)st;
    undo_.push_back(std::move(redo_.back()));
    redo_.pop_back();
    return true;
  }
  std::string undoLabel() const { return canUndo() ? undo_.back()->label() : ""; }
  std::string redoLabel() const { return canRedo() ? redo_.back()->label() : ""; }

 private:
  State* state_;
  std::vector<std::unique_ptr<Command>> undo_;
  std::vector<std::unique_ptr<Command>> redo_;
};

}  // namespace mimic
