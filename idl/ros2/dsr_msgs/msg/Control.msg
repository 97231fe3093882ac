# The start barrier and the end of a run (topics /dsr/<run>/control/up and control/down).
# kind is the IDL's enum ControlKind, which travels as a 32-bit integer.
uint32 READY=0
uint32 GO=1
uint32 FINISHED=2
uint32 SHUTDOWN=3
uint32 ABORT=4
uint32 REFUSE=5
uint32 PAUSE=6
uint32 RESUME=7
uint32 SUMMARY=8
uint32 BETA=9
uint64 run_id
uint64 fingerprint
uint32 kind
uint32 sender_role   # 0 agent, 1 source, 2 monitor
uint32 sender_id     # agent id, 0 for source and monitor
int64 step
int64 time_ns
string<=200 text
uint64 instance
int64 started_ns
uint32 pid
uint64[] instances
uint32 subject
uint32 pause
