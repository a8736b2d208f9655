// EditHistory (util/edit_history.h), the undo stack the mask and curve editors share, on a
// plain vector state: failed commands change nothing and are not recorded, undo and redo
// walk the stacks in order, a new command clears redo, labels follow the stacks.
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mimic/util/edit_history.h"

namespace mimic {
namespace {

using State = std::vector<int>;

// Appends a value; refuses negative ones (as a command refuses bad data) without touching the
// state.
class Append : public EditCommand<State> {
 public:
  explicit Append(int value) : value_(value) {}
  Status apply(State& s) override {
    if (value_ < 0) return Error{"negative value " + std::to_string(value_)};
    s.push_back(value_);
    return {};
  }
  void revert(State& s) override { s.pop_back(); }
  std::string label() const override { return "append " + std::to_string(value_); }

 private:
  int value_;
};

std::unique_ptr<EditCommand<State>> append(int v) {
  return std::make_unique<Append>(v);
}

TEST(EditHistory, FailedCommandChangesNothingAndIsNotRecorded) {
  State s{7};
  EditHistory<State> h(&s);
  Status st = h.execute(append(-1));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("negative value -1"), std::string::npos);
  EXPECT_EQ(s, State{7});
  EXPECT_FALSE(h.canUndo());
  EXPECT_FALSE(h.undo());
}

TEST(EditHistory, UndoAndRedoWalkTheStacksInOrder) {
  State s;
  EditHistory<State> h(&s);
  for (int v : {1, 2, 3}) ASSERT_TRUE(h.execute(append(v)).ok());
  EXPECT_EQ(h.undoLabel(), "append 3");
  EXPECT_EQ(h.redoLabel(), "");
  ASSERT_TRUE(h.undo());
  ASSERT_TRUE(h.undo());
  EXPECT_EQ(s, State{1});
  EXPECT_EQ(h.undoLabel(), "append 1");
  EXPECT_EQ(h.redoLabel(), "append 2");
  ASSERT_TRUE(h.redo());
  EXPECT_EQ(s, (State{1, 2}));
  ASSERT_TRUE(h.undo());
  ASSERT_TRUE(h.undo());
  EXPECT_TRUE(s.empty());
  EXPECT_FALSE(h.undo());
  EXPECT_TRUE(h.canRedo());
  while (h.redo()) {
  }
  EXPECT_EQ(s, (State{1, 2, 3}));
}

TEST(EditHistory, NewCommandClearsRedoButAFailedOneDoesNot) {
  State s;
  EditHistory<State> h(&s);
  ASSERT_TRUE(h.execute(append(1)).ok());
  ASSERT_TRUE(h.execute(append(2)).ok());
  ASSERT_TRUE(h.undo());
  EXPECT_FALSE(h.execute(append(-5)).ok());
  EXPECT_TRUE(h.canRedo());  // a refused edit leaves the redo stack alone
  ASSERT_TRUE(h.execute(append(9)).ok());
  EXPECT_FALSE(h.canRedo());
  EXPECT_FALSE(h.redo());
  EXPECT_EQ(s, (State{1, 9}));
  ASSERT_TRUE(h.undo());
  ASSERT_TRUE(h.undo());
  EXPECT_TRUE(s.empty());
}

}  // namespace
}  // namespace mimic
