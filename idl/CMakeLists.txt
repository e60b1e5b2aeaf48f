# fastddsgen-generated message library (filled by the foundation work)
