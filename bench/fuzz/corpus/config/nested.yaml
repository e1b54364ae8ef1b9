low:
  td3:
    hidden: 32,32
    gamma: 0.9
total_steps: 100
high_level: none
