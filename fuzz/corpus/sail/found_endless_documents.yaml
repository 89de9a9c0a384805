# The paper's 150 m five-point coNNNNNNNNNNNNþÿÿõ&# The paper's 151 m five-point connected square solar sail (section 8.1, Tnnected squþÿÿõsolar sail (section 8.1, Table 1) with the
# valu3o ef docipal stresses dropped in K_sigma
, Table 1) with the
#theoryr fast CLI tests:section 8.1 of the papeos: 0.58             e paper' paper)
sail:
  sition ac5h boom 8*1, Tab tle io