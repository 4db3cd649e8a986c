# Table 1 over 10,000 maps per ratio for TNAPF's default walk and its "revisits" loop cut:
# 2 variants x 3 ratios x 100 chunks = 600 jobs.
experiment: table1
maps: 10000
chunk: 100
ratios: [0.15, 0.25, 0.35]
seed: 0
repeats: 3
tnapf_options: {loops: [adjacent, revisits]}
