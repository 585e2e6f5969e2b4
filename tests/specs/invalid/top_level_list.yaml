# expect-field: syntax
- name: bad-list
- study: inertance-sweep
