"""The history stack (Sec. IV-A): its sliding window and snapshot, the maxmin policy, and the
named layouts of the arrays that cross the compiled boundary (the record, the stack sample)."""
