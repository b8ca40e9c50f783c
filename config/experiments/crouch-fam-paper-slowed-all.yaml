# crouch-fam-paper-slowed.yaml with the slow-down's opt-in triggers too: a joint's rise halves its
# rate, the balance margin shrinking short of a hold halves every joint's (docs/results.md, 11).
include: crouch-fam-paper-slowed.yaml
supervisor: {slow_on_rise: true, slow_on_shrink: true}
